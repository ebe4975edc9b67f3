#include "regions.hpp"

#include "redundancy.hpp"

#include "core/error.hpp"
#include "reference/reference_qp.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <random>

namespace empcc::bench {

namespace {

// Greedy full-row-rank subset of the exact active set, largest multipliers first (so the
// strongly active rows are kept and the weakly active, dependent ones go).
std::vector<int> independent_subset(const MpQP& qp, const QPSolution& sol) {
    std::vector<int> order = sol.active;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return sol.lambda(a) > sol.lambda(b); });
    const int n = qp.n_vars();
    std::vector<Eigen::VectorXd> basis;  // orthonormal basis of the span of the kept rows
    std::vector<int> kept;
    for (int r : order) {
        if (static_cast<int>(kept.size()) == n) break;
        Eigen::VectorXd v = qp.A.row(r).transpose();
        const double norm = v.norm();
        for (const auto& q : basis) v -= q.dot(v) * q;
        if (v.norm() <= 1e-9 * norm) continue;
        basis.push_back(v.normalized());
        kept.push_back(r);
    }
    std::sort(kept.begin(), kept.end());
    return kept;
}

Region build_region(const MpQP& qp, const Eigen::VectorXd& theta, const QPSolution& sol) {
    const int n = qp.n_vars(), m = qp.n_rows(), d = qp.n_params();
    Region reg;
    reg.theta = theta;
    reg.active = independent_subset(qp, sol);
    reg.active_exact = static_cast<int>(sol.active.size());
    reg.dropped = reg.active_exact - static_cast<int>(reg.active.size());
    const int w = static_cast<int>(reg.active.size());

    // KKT: [H A_W'; A_W 0] [U; lambda_W] = [-f - F theta; b_W + S_W theta], affine in theta.
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + w, n + w);
    Eigen::MatrixXd rhs(n + w, d + 1);  // columns: theta part, then constant
    kkt.topLeftCorner(n, n) = qp.H;
    rhs.topRows(n) << -qp.F, -qp.f;
    for (int i = 0; i < w; ++i) {
        const int r = reg.active[i];
        kkt.block(n + i, 0, 1, n) = qp.A.row(r);
        kkt.block(0, n + i, n, 1) = qp.A.row(r).transpose();
        rhs.block(n + i, 0, 1, d) = qp.S.row(r);
        rhs(n + i, d) = qp.b(r);
    }
    const Eigen::MatrixXd X = kkt.fullPivLu().solve(rhs);
    const Eigen::MatrixXd K = X.topLeftCorner(n, d), L = X.bottomLeftCorner(w, d);
    const Eigen::VectorXd k = X.topRightCorner(n, 1), l = X.bottomRightCorner(w, 1);
    reg.law_error = (K * theta + k - sol.U).cwiseAbs().maxCoeff();

    std::vector<char> in_w(static_cast<size_t>(m), 0);
    for (int r : reg.active) in_w[r] = 1;
    std::vector<Eigen::RowVectorXd> rows;
    std::vector<double> rhs_rows;
    auto add = [&](const Eigen::RowVectorXd& a, double beta, std::string name, bool box) {
        const double norm = a.norm();
        if (norm <= 1e-12 * (1 + std::abs(beta))) {  // constant row: always satisfied here
            ++reg.zero_rows;
            return;
        }
        rows.push_back(a / norm);
        rhs_rows.push_back(beta / norm);
        reg.names.push_back(std::move(name));
        reg.box.push_back(box ? 1 : 0);
    };
    for (int i = 0; i < m; ++i)
        if (!in_w[i]) add(qp.A.row(i) * K - qp.S.row(i), qp.b(i) - qp.A.row(i).dot(k), qp.row_names[i], false);
    for (int i = 0; i < w; ++i) add(-L.row(i), l(i), "lambda[" + qp.row_names[reg.active[i]] + "]", false);
    for (int j = 0; j < d; ++j) {
        Eigen::RowVectorXd e = Eigen::RowVectorXd::Zero(d);
        e(j) = 1;
        add(e, qp.theta_box.hi(j), qp.theta_box.names[j] + "<=hi", true);
        add(-e, -qp.theta_box.lo(j), qp.theta_box.names[j] + ">=lo", true);
    }
    reg.A.resize(static_cast<Eigen::Index>(rows.size()), d);
    reg.b.resize(static_cast<Eigen::Index>(rows.size()));
    for (size_t i = 0; i < rows.size(); ++i) {
        reg.A.row(static_cast<Eigen::Index>(i)) = rows[i];
        reg.b(static_cast<Eigen::Index>(i)) = rhs_rows[i];
    }
    reg.violation = (reg.A * theta - reg.b).maxCoeff();
    return reg;
}

// A point in the relative interior of facet f of reg: the centre of the largest ball of the
// facet's hyperplane inside the region (rows i != f shrunk by the norm of their part along
// the hyperplane), with its radius.
bool facet_centre(LpSolver& lp, const Region& reg, const std::vector<int>& facets, int f, Eigen::VectorXd& x,
                  double& radius) {
    const int d = static_cast<int>(reg.A.cols());
    const Eigen::RowVectorXd af = reg.A.row(f);
    Eigen::MatrixXd A(static_cast<Eigen::Index>(facets.size()) + 1, d + 1);
    Eigen::VectorXd b(A.rows());
    Eigen::Index r = 0;
    for (int i : facets) {
        const Eigen::RowVectorXd ai = reg.A.row(i);
        A.row(r) << ai, (i == f ? 0.0 : (ai - ai.dot(af) * af).norm());
        b(r++) = reg.b(i);
    }
    A.row(r) << -af, 0.0;  // with row f itself: a_f x = b_f
    b(r) = -reg.b(f);
    lp.load(A, b);
    Eigen::VectorXd c = Eigen::VectorXd::Zero(d + 1);
    c(d) = 1;
    const LpAnswer a = lp.maximize(c, 0.0);
    if (a.status != LpAnswer::Optimal || !a.above) return false;
    x = a.x.head(d);
    radius = a.value;
    return true;
}

}  // namespace

std::vector<Region> sample_regions(const MpQP& qp, const InstanceOptions& opt, LpSolver* lp, InstanceStats& stats) {
    const int d = qp.n_params();
    std::mt19937_64 rng(opt.seed);
    std::vector<std::uniform_real_distribution<double>> coord;
    for (int j = 0; j < d; ++j) coord.emplace_back(qp.theta_box.lo(j), qp.theta_box.hi(j));

    // Distinct optimal active sets, each with the first point that had it.
    std::map<std::vector<int>, std::pair<Eigen::VectorXd, bool>> found;  // -> (theta, from walk)
    std::deque<std::vector<int>> frontier;
    stats = InstanceStats{};
    for (int s = 0; s < opt.samples; ++s) {
        Eigen::VectorXd theta(d);
        for (int j = 0; j < d; ++j) theta(j) = coord[j](rng);
        ++stats.samples;
        try {
            const QPSolution sol = solve_reference_qp(qp, theta);
            if (found.emplace(sol.active, std::make_pair(theta, false)).second) frontier.push_back(sol.active);
        } catch (const NumericalError&) {  // theta outside the feasible set of the QP
            ++stats.infeasible;
        }
    }
    stats.distinct = static_cast<int>(found.size());

    // Across facets: the QP just beyond each facet's centre names the neighbour.
    std::shuffle(frontier.begin(), frontier.end(), rng);
    while (lp && stats.walked < opt.walk && !frontier.empty()) {
        // Random order over the frontier: reaches deeper than plain breadth-first.
        std::swap(frontier.front(), frontier[std::uniform_int_distribution<size_t>(0, frontier.size() - 1)(rng)]);
        const Eigen::VectorXd theta = found.at(frontier.front()).first;
        frontier.pop_front();
        const Region reg = build_region(qp, theta, solve_reference_qp(qp, theta));
        const Chebyshev ch = chebyshev(*lp, reg);
        if (!ch.ok || !ch.positive) continue;
        const FacetResult fr = facets_clarkson(*lp, reg, ch.centre);
        for (int f : fr.facets) {
            if (reg.box[f] || stats.walked >= opt.walk) continue;
            Eigen::VectorXd xc;
            double rf = 0;
            if (!facet_centre(*lp, reg, fr.facets, f, xc, rf)) continue;
            const Eigen::VectorXd beyond = xc + std::min(opt.step, 0.1 * rf) * reg.A.row(f).transpose();
            try {
                const QPSolution sol = solve_reference_qp(qp, beyond);
                if (found.emplace(sol.active, std::make_pair(beyond, true)).second) {
                    frontier.push_back(sol.active);
                    ++stats.walked;
                }
            } catch (const NumericalError&) {  // beyond the feasible set: a boundary facet
            }
        }
    }

    // A random choice, half among the sampled and half among the walked active sets (each
    // region counts once, as in an enumeration).
    std::vector<std::pair<Eigen::VectorXd, bool>> sampled, walked, chosen;
    for (const auto& kv : found) (kv.second.second ? walked : sampled).push_back(kv.second);
    std::shuffle(sampled.begin(), sampled.end(), rng);
    std::shuffle(walked.begin(), walked.end(), rng);
    for (size_t i = 0; static_cast<int>(chosen.size()) < opt.regions && (i < sampled.size() || i < walked.size());
         ++i) {
        if (i < sampled.size()) chosen.push_back(sampled[i]);
        if (i < walked.size() && static_cast<int>(chosen.size()) < opt.regions) chosen.push_back(walked[i]);
    }

    std::vector<Region> out;
    for (const auto& [theta, walked] : chosen) {
        Region reg = build_region(qp, theta, solve_reference_qp(qp, theta));
        reg.from_walk = walked;
        ++stats.regions;
        if (reg.dropped > 0) ++stats.licq_failures;
        stats.max_active = std::max(stats.max_active, reg.active_exact);
        stats.max_law_error = std::max(stats.max_law_error, reg.law_error);
        stats.max_violation = std::max(stats.max_violation, reg.violation);
        out.push_back(std::move(reg));
    }
    return out;
}

}  // namespace empcc::bench
