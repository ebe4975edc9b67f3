#include "engine/certify.hpp"

#include "numerics/dual_qp.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"

#include <algorithm>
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
}  // namespace

PartitionSummary summarize(const Partition& part) {
    PartitionSummary s;
    s.regions = part.regions.size();
    if (part.regions.empty()) return s;
    double scale = 0;  // laws compared relative to the largest |k0| or |K0| entry
    for (const auto& r : part.regions) scale = std::max({scale, std::abs(r.k0), r.K0.cwiseAbs().maxCoeff()});
    const double tol = 1e-9 * std::max(scale, 1.0);
    std::vector<std::vector<long long>> laws;  // (K0, k0) on a grid of step tol
    std::vector<double> radii;
    std::size_t facets = 0;
    for (const auto& r : part.regions) {
        std::vector<long long> law;
        for (Eigen::Index i = 0; i < r.K0.size(); ++i) law.push_back(std::llround(r.K0(i) / tol));
        law.push_back(std::llround(r.k0 / tol));
        laws.push_back(std::move(law));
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
    std::unordered_multimap<std::uint64_t, std::size_t> by_active;
    for (std::size_t i = 0; i < part.regions.size(); ++i) {
        const auto& a = part.regions[i].active;
        by_active.emplace(key_of(a), i);
    }
    const DualQP dual(qp.H, qp.A);
    const LawSolver laws(qp);
    // The samples are drawn up front, so the result does not depend on the thread count.
    const std::vector<Eigen::VectorXd> thetas = random_points(qp.theta_box, samples, seed);

    SampleCheck out;
    out.samples = samples;
    std::mutex mu;
    auto check = [&](std::size_t s) {
        const Eigen::VectorXd& th = thetas[s];
        const QpOutcome o = oracle.solve(qp, th);
        if (!o.optimal()) {
            std::lock_guard<std::mutex> lk(mu);
            ++(o.status == QpStatus::Infeasible ? out.infeasible : out.failed);
            return;
        }
        const QPSolution& ref = o.solution;
        int found = -1;
        const DualQP::Result g = dual.solve(qp.f + qp.F * th, qp.b + qp.S * th);
        auto [lo, hi] = by_active.equal_range(key_of(g.working));
        for (auto it = lo; it != hi && found < 0; ++it)
            if (contains(part.regions[it->second], th, locate_tol)) found = static_cast<int>(it->second);
        const bool scanned = found < 0;
        for (std::size_t i = 0; i < part.regions.size() && found < 0; ++i)
            if (contains(part.regions[i], th, locate_tol)) found = static_cast<int>(i);
        double err = 0;
        if (found >= 0) {
            const AffineLaw law = laws(part.regions[found].active);
            err = (law.K * th + law.k - ref.U).cwiseAbs().maxCoeff();
        }
        std::lock_guard<std::mutex> lk(mu);
        out.scanned += scanned;
        if (found < 0) {
            if (out.not_located++ == 0 && out.mismatched == 0) out.worst_theta = th;
            return;
        }
        if (err > tol) ++out.mismatched;
        if (err > out.max_error) {
            out.max_error = err;
            if (out.not_located == 0) out.worst_theta = th;
        }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < std::max(1, threads); ++t)
        pool.emplace_back([&, t] {
            for (std::size_t s = static_cast<std::size_t>(t); s < samples; s += static_cast<std::size_t>(std::max(1, threads)))
                check(s);
        });
    for (auto& t : pool) t.join();
    return out;
}

}  // namespace empcc
