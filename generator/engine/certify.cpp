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

    // Index of a region containing theta (all rows within locate_tol), or -1; scanned: the
    // first guess failed.
    int locate(const Eigen::VectorXd& th, bool& scanned) const {
        int found = -1;
        const DualQP::Result g = dual_.solve(qp_.f + qp_.F * th, qp_.b + qp_.S * th);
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

// What one sample showed: the reference's verdict, and for a feasible sample its region
// (-1: none) and the law's error there.
struct SampleOutcome {
    QpStatus status = QpStatus::Optimal;
    bool scanned = false;
    int region = -1;
    double error = 0;
};

SampleOutcome check_sample(const MpQP& qp, const QpOracle& oracle, const SampleLocator& where, const LawSolver& laws,
                           const Partition& part, const Eigen::VectorXd& th) {
    SampleOutcome s;
    const QpOutcome o = oracle.solve(qp, th);
    s.status = o.status;
    if (!o.optimal()) return s;
    s.region = where.locate(th, s.scanned);
    if (s.region < 0) return s;
    const AffineLaw law = laws(part.regions[static_cast<std::size_t>(s.region)].active);
    s.error = (law.K * th + law.k - o.solution.U).cwiseAbs().maxCoeff();
    return s;
}

// The sample's outcome counted in out; worst_theta is the first not-located sample, else
// the one of the largest error.
void count_sample(const SampleOutcome& s, const Eigen::VectorXd& th, double tol, SampleCheck& out) {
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
    const LawSolver laws(qp);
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
                const SampleOutcome s = check_sample(qp, oracle, where, laws, part, thetas[i]);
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
