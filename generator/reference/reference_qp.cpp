#include "reference/reference_qp.hpp"

#include "core/error.hpp"
#include "core/tolerances.hpp"
#include "numerics/gmpzf_ratio.hpp"

#include <CGAL/Gmpzf.h>
#include <CGAL/QP_functions.h>
#include <CGAL/QP_models.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

namespace empcc {

namespace {
using ET = CGAL::Gmpzf;
using Solution = CGAL::Quadratic_program_solution<ET>;

// The program as CGAL reads it, in dense arrays of exact numbers: q = f + F theta and
// b + S theta rounded to double would move each row by ~1e-16, as much as the slack of rows
// that stay active to ~1e-16 over the parameter box (cart velocity at a steady state in long
// move blocks), and decide their activity. (CGAL's Quadratic_program keeps sparse maps, whose
// lookups with Gmpzf entries made the paper's c = 50 exploration 25 % slower.)
struct ExactProgram {
    std::vector<ET> A, D;  // A column-major (n x m), 2D = H row-major (n x n)
    std::vector<const ET*> a, d;  // column / row starts
    std::vector<ET> b, c, l, u;
    std::vector<CGAL::Comparison_result> r;
    std::unique_ptr<bool[]> fl, fu;
    using Model = CGAL::Quadratic_program_from_iterators<
        std::vector<const ET*>::const_iterator, std::vector<ET>::const_iterator,
        std::vector<CGAL::Comparison_result>::const_iterator, const bool*, std::vector<ET>::const_iterator, const bool*,
        std::vector<ET>::const_iterator, std::vector<const ET*>::const_iterator, std::vector<ET>::const_iterator>;
    Model model() const {
        const int n = static_cast<int>(c.size()), m = static_cast<int>(b.size());
        return Model(n, m, a.begin(), b.begin(), r.begin(), fl.get(), l.begin(), fu.get(), u.begin(), d.begin(),
                     c.begin());
    }
};

// v + M theta in exact arithmetic (the double data and theta taken as exact).
std::vector<ET> affine_exact(const Eigen::VectorXd& v, const Eigen::MatrixXd& M, const Eigen::VectorXd& theta) {
    std::vector<ET> out(static_cast<std::size_t>(v.size()));
    for (Eigen::Index i = 0; i < v.size(); ++i) {
        ET x(v(i));
        for (Eigen::Index k = 0; k < theta.size(); ++k)
            if (M(i, k) != 0.0) x = x + ET(M(i, k)) * ET(theta(k));
        out[static_cast<std::size_t>(i)] = x;
    }
    return out;
}

// Rows of the form +-U_j <= rhs are handed to CGAL as variable bounds: its solver treats
// bounds implicitly, about 25 times faster than general rows on the crane QP (c = 50: 1.3 s to
// 50 ms, docs/results.md), and
// exact because a coefficient of +-1 needs no division.
struct BoundRows {
    std::vector<int> upper, lower;  // per variable: the row that is its tightest bound, or -1
    std::vector<char> is_bound;  // per row
};

BoundRows find_bound_rows(const MpQP& qp, const std::vector<ET>& rhs) {
    const int n = qp.n_vars(), m = qp.n_rows();
    BoundRows br{std::vector<int>(n, -1), std::vector<int>(n, -1), std::vector<char>(m, 0)};
    for (int r = 0; r < m; ++r) {
        int j = -1, nnz = 0;
        for (int k = 0; k < n; ++k)
            if (qp.A(r, k) != 0.0) {
                j = k;
                ++nnz;
            }
        if (nnz != 1 || std::abs(qp.A(r, j)) != 1.0) continue;
        // +U_j <= rhs is an upper bound rhs; -U_j <= rhs a lower bound -rhs.
        const bool up = qp.A(r, j) > 0;
        int& slot = up ? br.upper[j] : br.lower[j];
        const bool tighter = slot < 0 || rhs[r] < rhs[slot];  // the smaller rhs binds either way
        if (tighter) slot = r;
    }
    for (int j = 0; j < n; ++j) {
        if (br.upper[j] >= 0) br.is_bound[br.upper[j]] = 1;
        if (br.lower[j] >= 0) br.is_bound[br.lower[j]] = 1;
    }
    return br;
}

// CGAL on the rows with use[r] (bound rows always). Rows left out that the exact optimiser
// violates go to violated; then the outcome is not the QP's.
QpOutcome solve_rows(const MpQP& qp, const Eigen::VectorXd& theta, const std::vector<char>& use,
                     std::vector<int>& violated) {
    const int n = qp.n_vars(), m = qp.n_rows();
    const Eigen::VectorXd q = qp.f + qp.F * theta;  // for the KKT check in double
    const std::vector<ET> q_exact = affine_exact(qp.f, qp.F, theta), rhs = affine_exact(qp.b, qp.S, theta);
    const BoundRows br = find_bound_rows(qp, rhs);

    // CGAL minimises x'Dx + c'x and reads entries of 2D, so 2D = H gives 1/2 x'Hx.
    ExactProgram prog;
    std::vector<int> general;  // rows passed as constraints, in CGAL's order
    for (int r = 0; r < m; ++r)
        if (!br.is_bound[r] && use[r]) general.push_back(r);
    const std::size_t ng = general.size(), nv = static_cast<std::size_t>(n);
    prog.A.resize(nv * ng);
    prog.D.resize(nv * nv);
    prog.fl.reset(new bool[nv]);
    prog.fu.reset(new bool[nv]);
    prog.l.assign(nv, ET(0));
    prog.u.assign(nv, ET(0));
    for (int j = 0; j < n; ++j) {
        const std::size_t col = static_cast<std::size_t>(j);
        for (std::size_t g = 0; g < ng; ++g) prog.A[col * ng + g] = ET(qp.A(general[g], j));
        for (int i = 0; i < n; ++i) prog.D[col * nv + static_cast<std::size_t>(i)] = ET(qp.H(j, i));
        prog.a.push_back(prog.A.data() + col * ng);
        prog.d.push_back(prog.D.data() + col * nv);
        prog.fu[col] = br.upper[j] >= 0;
        prog.fl[col] = br.lower[j] >= 0;
        if (prog.fu[col]) prog.u[col] = rhs[br.upper[j]];
        if (prog.fl[col]) prog.l[col] = -rhs[br.lower[j]];
    }
    for (int r : general) prog.b.push_back(rhs[r]);
    prog.r.assign(ng, CGAL::SMALLER);
    prog.c = q_exact;
    const auto infeasible = [&] {
        std::ostringstream msg;
        msg.precision(17);
        msg << "the QP is infeasible at theta = (" << theta.transpose() << ")";
        return QpOutcome{QpStatus::Infeasible, {}, msg.str()};
    };
    // CGAL requires l <= u of its bounds; crossed bounds are infeasibility it never sees.
    for (int j = 0; j < n; ++j)
        if (br.upper[j] >= 0 && br.lower[j] >= 0 && -rhs[br.lower[j]] > rhs[br.upper[j]]) return infeasible();
    // Exact Dantzig pricing: CGAL's default (filtered partial pricing) stops at non-optimal
    // points on the c = 50 crane QP, whose H has entries near 1e-6 (a test pins one); exact
    // pricing costs about 1.5x and is what a reference must be.
    CGAL::Quadratic_program_options options;
    options.set_pricing_strategy(CGAL::QP_DANTZIG);
    const Solution s = CGAL::solve_quadratic_program(prog.model(), ET(), options);
    if (s.is_infeasible()) return infeasible();
    if (!s.is_optimal()) return {QpStatus::Failed, {}, "the reference QP solver reached no optimum (unbounded?)"};

    // Exact optimiser U = num / den; a row is active iff its exact slack is zero.
    const std::vector<ET> num(s.variable_numerators_begin(), s.variable_numerators_end());
    const ET den = s.variables_common_denominator();
    QPSolution sol;
    sol.U.resize(n);
    for (int j = 0; j < n; ++j) sol.U(j) = gmpzf_ratio(num[j], den);
    for (int r = 0; r < m; ++r) {
        ET slack = rhs[r] * den;
        for (int k = 0; k < n; ++k)
            if (qp.A(r, k) != 0.0) slack = slack - ET(qp.A(r, k)) * num[k];
        if (CGAL::is_zero(slack))
            sol.active.push_back(r);
        else if (CGAL::is_negative(slack))
            violated.push_back(r);
    }
    if (!violated.empty()) return {QpStatus::Failed, {}, "rows left out are violated"};

    // CGAL's certificate gives the general rows' multipliers (HU + q + A'lambda = 0);
    // an active bound's multiplier is what remains of the gradient in its coordinate.
    sol.lambda = Eigen::VectorXd::Zero(m);
    {
        auto it = s.optimality_certificate_begin();
        for (size_t g = 0; g < general.size(); ++g, ++it)
            sol.lambda(general[g]) = gmpzf_ratio(it->numerator(), it->denominator());
    }
    const Eigen::VectorXd HU = qp.H * sol.U;
    const Eigen::VectorXd grad = HU + q + qp.A.transpose() * sol.lambda;
    for (int j = 0; j < n; ++j) {
        const bool at_up = br.upper[j] >= 0 && CGAL::is_zero(rhs[br.upper[j]] * den - num[j]);
        const bool at_lo = br.lower[j] >= 0 && CGAL::is_zero(-rhs[br.lower[j]] * den - num[j]);
        if (at_up && grad(j) < 0)
            sol.lambda(br.upper[j]) = -grad(j);
        else if (at_lo && grad(j) > 0)
            sol.lambda(br.lower[j]) = grad(j);
    }

    set_kkt_residuals(qp, theta, sol);
    // The reference checks itself: the exact solution, rounded once, satisfies KKT to ~1e-15.
    if (sol.kkt_residual() > Tolerances::reference_kkt || (sol.lambda.array() < 0).any())
        return {QpStatus::Failed,
                {},
                "the reference QP solution fails its KKT check (residual " + std::to_string(sol.kkt_residual()) + ")"};
    return {QpStatus::Optimal, std::move(sol), {}};
}

}  // namespace

QpOutcome ReferenceQp::solve(const MpQP& qp, const Eigen::VectorXd& theta) const {
    std::vector<int> violated;
    return solve_rows(qp, theta, std::vector<char>(static_cast<std::size_t>(qp.n_rows()), 1), violated);
}

// Constraint generation: the optimum of a subset of the rows that satisfies all the others
// (exactly) is the QP's. Each round adds at least one row, so it ends; an infeasible subset
// means an infeasible QP.
QpOutcome ReferenceQp::solve_near(const MpQP& qp, const Eigen::VectorXd& theta, const std::vector<int>& rows) const {
    std::vector<char> use(static_cast<std::size_t>(qp.n_rows()), 0);
    for (int r : rows) {
        if (r < 0 || r >= qp.n_rows())
            return {QpStatus::Failed, {}, "solve_near: row " + std::to_string(r) + " out of range"};
        use[static_cast<std::size_t>(r)] = 1;
    }
    for (;;) {
        std::vector<int> violated;
        QpOutcome o = solve_rows(qp, theta, use, violated);
        if (violated.empty()) return o;
        for (int r : violated) use[static_cast<std::size_t>(r)] = 1;
    }
}

const QpOracle& reference_oracle() {
    static const ReferenceQp oracle;
    return oracle;
}

QPSolution solve_reference_qp(const MpQP& qp, const Eigen::VectorXd& theta) {
    QpOutcome o = ReferenceQp().solve(qp, theta);
    if (o.status == QpStatus::Infeasible)
        throw Infeasible(o.message +
                         ": no input sequence keeps the predicted constraints (for a crane, the cart "
                         "velocity within its limits) from this parameter");
    if (!o.optimal()) throw NumericalError(o.message);
    return std::move(o.solution);
}

}  // namespace empcc
