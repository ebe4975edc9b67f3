// The summary of a partition and its sampled check against the reference QP (certify.hpp).
#include "engine/certify.hpp"

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/text.hpp"
#include "numerics/dual_qp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <random>
#include <thread>
#include <unordered_map>

namespace empcc {

namespace {

template <class Rows>
std::uint64_t key_of(const Rows& W) {
    Fnv1a f;
    for (auto r : W) f.add(static_cast<std::uint64_t>(r));
    return f.h;
}

// Step of the grid first-move laws are compared on: law_identity relative to the largest
// |k0| or |K0| entry.
double first_move_grid(const Partition& part) {
    double scale = 0;
    for (const auto& r : part.regions) scale = std::max({scale, std::abs(r.k0), r.K0.cwiseAbs().maxCoeff()});
    return part.tolerances.law_identity * std::max(scale, 1.0);
}

// (K0, k0) on the grid of step tol.
std::vector<long long> first_move_cell(const CriticalRegion& r, double tol) {
    std::vector<long long> law;
    for (Eigen::Index i = 0; i < r.K0.size(); ++i) law.push_back(std::llround(r.K0(i) / tol));
    law.push_back(std::llround(r.k0 / tol));
    return law;
}

// Finds the region of a sample: among the regions of the engine's active set at theta first
// (by hash, confirmed geometrically), among all where that fails.
class SampleLocator {
public:
    SampleLocator(const MpQP& qp, const Partition& part, double locate_tol)
        : qp_(qp), part_(part), tol_(locate_tol), dual_(qp.H, qp.A) {
        for (std::size_t i = 0; i < part.regions.size(); ++i) by_active_.emplace(key_of(part.regions[i].active), i);
    }

    // The fast QP at theta (dual active set, double).
    DualQP::Result fast(const Eigen::VectorXd& th) const { return dual_.solve(qp_.f + qp_.F * th, qp_.b + qp_.S * th); }

    // Index of a region containing theta (all rows within locate_tol), or -1, the regions of
    // the fast QP's working set g tried first; scanned: that guess failed.
    int locate(const Eigen::VectorXd& th, const DualQP::Result& g, bool& scanned) const {
        int found = -1;
        auto [lo, hi] = by_active_.equal_range(key_of(g.working));
        for (auto it = lo; it != hi && found < 0; ++it)
            if (contains(part_.regions[it->second], th, tol_)) found = static_cast<int>(it->second);
        scanned = found < 0;
        for (std::size_t i = 0; i < part_.regions.size() && found < 0; ++i)
            if (contains(part_.regions[i], th, tol_)) found = static_cast<int>(i);
        return found;
    }

private:
    const MpQP& qp_;
    const Partition& part_;
    const double tol_;
    const DualQP dual_;
    std::unordered_multimap<std::uint64_t, std::size_t> by_active_;
};

// The regions' laws U = K theta + k, each solved from its active set once, when first needed.
class RegionLaws {
public:
    RegionLaws(const MpQP& qp, const Partition& part) : solver_(qp), part_(part), laws_(part.regions.size()) {}
    Eigen::VectorXd at(std::size_t region, const Eigen::VectorXd& th) const {
        std::shared_ptr<const AffineLaw> law;
        {
            std::lock_guard<std::mutex> lk(mu_);
            law = laws_[region];
        }
        if (!law) {
            law = std::make_shared<const AffineLaw>(solver_(part_.regions[region].active));
            std::lock_guard<std::mutex> lk(mu_);
            laws_[region] = law;
        }
        return law->K * th + law->k;
    }

private:
    const LawSolver solver_;
    const Partition& part_;
    mutable std::mutex mu_;
    mutable std::vector<std::shared_ptr<const AffineLaw>> laws_;
};

// What one sample showed: the verdict, and for a feasible sample its region (-1: none) and
// the law's error there; exact: the exact reference QP decided.
struct SampleOutcome {
    QpStatus status = QpStatus::Optimal;
    bool scanned = false, exact = false;
    int region = -1;
    double error = 0;
};

// The fast path's acceptance: the law and the fast QP agree to this fraction of tol. Their
// first moves agree to ~1e-12 at almost every sample; where the fast QP's solution is less
// accurate (its KKT residual bounds no error in U for the crane's ill-conditioned H: 9e-5 seen
// at c = 5) the exact QP decides.
constexpr double fast_agreement = 1e-3;

// First without an exact QP: the fast QP's solution at theta passes the KKT check the exact
// reference applies to its own rounded solutions (Tolerances::reference_kkt, multipliers >= 0),
// the region holding theta is one of its working set (so its law solves the same KKT system,
// in 50 digits), and that region's first move, the law the controller stores, agrees with the
// fast QP's to fast_agreement tol. Any other sample (infeasible for the fast QP, a larger
// residual, located in another active set's region, as under LICQ failure, or a difference)
// goes to the exact reference QP and the region's whole law, as all samples did; a region
// already located is not searched again.
SampleOutcome check_sample(const MpQP& qp, const QpOracle& oracle, const SampleLocator& where, const RegionLaws& laws,
                           const Partition& part, const Eigen::VectorXd& th, double tol) {
    SampleOutcome s;
    bool located = false;  // s.region and s.scanned hold where theta lies
    const DualQP::Result g = where.fast(th);
    if (g.feasible) {
        QPSolution d;
        d.U = g.U;
        d.lambda = Eigen::VectorXd::Zero(qp.A.rows());
        for (std::size_t k = 0; k < g.working.size(); ++k) d.lambda(g.working[k]) = g.lambda(static_cast<Eigen::Index>(k));
        set_kkt_residuals(qp, th, d);
        if (d.kkt_residual() <= Tolerances::reference_kkt && (d.lambda.array() >= 0).all()) {
            s.region = where.locate(th, g, s.scanned);
            located = true;
            if (s.region >= 0) {
                const CriticalRegion& r = part.regions[static_cast<std::size_t>(s.region)];
                const bool same_set = std::equal(r.active.begin(), r.active.end(), g.working.begin(), g.working.end());
                s.error = std::abs(r.K0.dot(th) + r.k0 - g.U(0));
                if (same_set && s.error <= fast_agreement * tol) return s;
            }
        }
    }
    s.exact = true;
    const QpOutcome o = oracle.solve(qp, th);
    s.status = o.status;
    if (!o.optimal()) return s;
    if (!located) s.region = where.locate(th, g, s.scanned);
    if (s.region < 0) return s;
    s.error = (laws.at(static_cast<std::size_t>(s.region), th) - o.solution.U).cwiseAbs().maxCoeff();
    return s;
}

// The sample's outcome counted in out; worst_theta is the first not-located sample, else
// the one of the largest error.
void count_sample(const SampleOutcome& s, const Eigen::VectorXd& th, double tol, SampleCheck& out) {
    out.exact += s.exact;
    if (s.status != QpStatus::Optimal) {
        ++(s.status == QpStatus::Infeasible ? out.infeasible : out.failed);
        return;
    }
    out.scanned += s.scanned;
    if (s.region < 0) {
        if (out.not_located++ == 0 && out.mismatched == 0) out.worst_theta = th;
        return;
    }
    if (s.error > tol) ++out.mismatched;
    if (s.error > out.max_error) {
        out.max_error = s.error;
        if (out.not_located == 0) out.worst_theta = th;
    }
}

}  // namespace

PartitionSummary summarize(const Partition& part) {
    PartitionSummary s;
    s.regions = part.regions.size();
    if (part.regions.empty()) return s;
    const double tol = first_move_grid(part);
    std::vector<std::vector<long long>> laws;
    std::vector<double> radii;
    std::size_t facets = 0;
    for (const auto& r : part.regions) {
        laws.push_back(first_move_cell(r, tol));
        radii.push_back(r.radius);
        facets += static_cast<std::size_t>(r.G.rows());
        s.max_facets = std::max(s.max_facets, static_cast<std::size_t>(r.G.rows()));
        if (r.K0.cwiseAbs().maxCoeff() <= tol) ++s.constant_first_move;
    }
    std::sort(laws.begin(), laws.end());
    s.first_move_laws = static_cast<std::size_t>(std::unique(laws.begin(), laws.end()) - laws.begin());
    std::sort(radii.begin(), radii.end());
    s.min_radius = radii.front();
    s.median_radius = radii[radii.size() / 2];
    s.mean_facets = static_cast<double>(facets) / static_cast<double>(s.regions);
    return s;
}

std::vector<Eigen::VectorXd> random_points(const ParamBox& box, std::size_t n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Eigen::VectorXd> points(n, Eigen::VectorXd(box.lo.size()));
    for (Eigen::VectorXd& th : points)
        for (Eigen::Index i = 0; i < th.size(); ++i) th(i) = box.lo(i) + u(rng) * (box.hi(i) - box.lo(i));
    return points;
}

SampleCheck sample_check(const MpQP& qp, const QpOracle& oracle, const Partition& part, std::size_t samples, double tol,
                         std::uint64_t seed, int threads, double locate_tol) {
    const SampleLocator where(qp, part, locate_tol);
    const RegionLaws laws(qp, part);
    // The samples are drawn up front, so the result does not depend on the thread count.
    const std::vector<Eigen::VectorXd> thetas = random_points(qp.theta_box, samples, seed);
    SampleCheck out;
    out.samples = samples;
    std::mutex mu;
    const std::size_t stride = static_cast<std::size_t>(std::max(1, threads));
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < stride; ++t)
        pool.emplace_back([&, t] {
            for (std::size_t i = t; i < samples; i += stride) {
                const SampleOutcome s = check_sample(qp, oracle, where, laws, part, thetas[i], tol);
                std::lock_guard<std::mutex> lk(mu);
                count_sample(s, thetas[i], tol, out);
            }
        });
    for (auto& t : pool) t.join();
    return out;
}

void recheck_partition(const MpQP& qp, const QpOracle& oracle, const Partition& part, std::size_t samples, int threads,
                       const std::string& what) {
    const double tol = law_match_tolerance(qp, part.tolerances);
    const LawSolver laws(qp);
    char buf[160];
    for (std::size_t i = 0; i < part.regions.size(); ++i) {
        const CriticalRegion& r = part.regions[i];
        AffineLaw law;
        try {
            law = laws(r.active);
        } catch (const NumericalError&) {
            throw InputError(what + ": region " + std::to_string(i) + ": its active set has linearly dependent rows");
        }
        const double off = std::max((law.K.row(0) - r.K0).cwiseAbs().maxCoeff(), std::abs(law.k(0) - r.k0));
        if (!(off <= tol)) {
            std::snprintf(buf, sizeof buf, "its first-move law differs from its active set's by %.3g (tolerance %.3g)", off, tol);
            throw InputError(what + ": region " + std::to_string(i) + ": " + buf + "; solve it again");
        }
    }
    const SampleCheck c = sample_check(qp, oracle, part, samples, tol, 3, threads);
    if (c.passed()) return;
    std::snprintf(buf, sizeof buf, "of %zu random parameters, %zu lie in no region, %zu in a region whose law is off by more than %.3g, %zu without a QP verdict",
                  c.samples, c.not_located, c.mismatched, tol, c.failed);
    throw InputError(what + ": does not solve its problem: " + buf + " (first at theta = (" + join(c.worst_theta) +
                     ")); solve it again");
}

}  // namespace empcc
