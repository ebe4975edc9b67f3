#include "empcc/certify.hpp"

#include "empcc/dual_qp.hpp"
#include "empcc/error.hpp"
#include "empcc/reference_qp.hpp"
#include "fnv_hash.hpp"
#include "lp.hpp"
#include "polytope.hpp"

#include <algorithm>
#include <atomic>
#include <limits>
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

SampleCheck sample_check(const MpQP& qp, const Partition& part, std::size_t samples, double tol,
                         std::uint64_t seed, int threads, double locate_tol) {
    std::unordered_multimap<std::uint64_t, std::size_t> by_active;
    for (std::size_t i = 0; i < part.regions.size(); ++i) {
        const auto& a = part.regions[i].active;
        by_active.emplace(key_of(a), i);
    }
    const DualQP dual(qp.H, qp.A);
    const LawSolver laws(qp);
    // The samples are drawn up front, so the result does not depend on the thread count.
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Eigen::VectorXd> thetas(samples, Eigen::VectorXd(qp.n_params()));
    for (auto& th : thetas)
        for (Eigen::Index i = 0; i < th.size(); ++i)
            th(i) = qp.theta_box.lo(i) + u(rng) * (qp.theta_box.hi(i) - qp.theta_box.lo(i));

    SampleCheck out;
    out.samples = samples;
    std::mutex mu;
    auto check = [&](std::size_t s) {
        const Eigen::VectorXd& th = thetas[s];
        QPSolution ref;
        try {
            ref = solve_reference_qp(qp, th);
        } catch (const NumericalError&) {
            std::lock_guard<std::mutex> lk(mu);
            ++out.infeasible;
            return;
        }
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

// ---- coverage certificate ----

namespace empcc {

namespace {

constexpr double match_tol = 1e-9;  // twin facets agree to ~1e-13; this is the matching window

struct FacetRef {
    double w;               // canonical offset (sort key)
    Eigen::VectorXd g;      // canonical unit normal: first significant entry positive
    bool flipped;           // region lies on g theta >= w
    std::size_t region;
    int facet;
};

void canonical(const Eigen::VectorXd& g0, double w0, Eigen::VectorXd& g, double& w, bool& flipped) {
    Eigen::Index lead = 0;
    g0.cwiseAbs().maxCoeff(&lead);
    flipped = g0(lead) < 0;
    g = flipped ? Eigen::VectorXd(-g0) : g0;
    w = flipped ? -w0 : w0;
}

// A polytope inside the hyperplane h: rows G x <= w plus h itself; its in-hyperplane
// Chebyshev radius (projected row norms) decides whether it has positive (d-1)-measure.
struct Piece {
    Eigen::MatrixXd G;
    Eigen::VectorXd w;
};

Piece without_row(const CriticalRegion& r, int skip) {
    Piece p;
    poly::drop_row(r.G, r.w, skip, p.G, p.w);
    return p;
}

Piece with_rows(const Piece& p, const Eigen::MatrixXd& G, const Eigen::VectorXd& w) {
    Piece q;
    q.G.resize(p.G.rows() + G.rows(), p.G.cols());
    q.G << p.G, G;
    q.w.resize(q.G.rows());
    q.w << p.w, w;
    return q;
}

// max g x over the piece within h (d-dimensional LP; x is free within the rows).
double max_in(const Piece& p, const Eigen::RowVectorXd& h, double hw, const Eigen::RowVectorXd& g,
              const lp::Bounds& box) {
    const Eigen::Index m = p.G.rows();
    Eigen::MatrixXd G(m + 2, p.G.cols());
    Eigen::VectorXd w(m + 2);
    G << p.G, h, -h;
    w << p.w, hw, -hw;
    const lp::Result r = lp::maximize(G, w, poly::all_rows(m + 2), g.transpose(), box);
    return r.status == lp::Status::Optimal ? r.value : std::numeric_limits<double>::infinity();
}

// X minus Q (both in h). Only the rows of Q that cut X matter (the others hold on all of X);
// with V those rows in order, X \ Q is the union over k in V of X ∩ {q_k >= c_k} ∩ {q_j <= c_j,
// j in V before k}: disjoint pieces, kept when their in-facet inradius exceeds tol.
std::vector<Piece> subtract(const Piece& X, const Piece& Q, const Eigen::RowVectorXd& h, double hw, double tol,
                            const lp::Bounds& box) {
    // Bounding box of X (2d LPs) screens out most rows of Q without an LP of their own.
    const Eigen::Index d = X.G.cols();
    Eigen::VectorXd lo(d), hi(d);
    for (Eigen::Index i = 0; i < d; ++i) {
        const Eigen::RowVectorXd e = Eigen::RowVectorXd::Unit(d, i);
        hi(i) = max_in(X, h, hw, e, box);
        lo(i) = -max_in(X, h, hw, -e, box);
    }
    std::vector<Eigen::Index> V;
    for (Eigen::Index k = 0; k < Q.G.rows(); ++k) {
        const Eigen::RowVectorXd q = Q.G.row(k);
        const double bound = (q.array().max(0) * hi.transpose().array() + q.array().min(0) * lo.transpose().array()).sum();
        if (bound > Q.w(k) + tol && max_in(X, h, hw, q, box) > Q.w(k) + tol) V.push_back(k);
    }
    std::vector<Piece> out;
    for (std::size_t i = 0; i < V.size(); ++i) {
        Eigen::MatrixXd G(static_cast<Eigen::Index>(i + 1), Q.G.cols());
        Eigen::VectorXd w(G.rows());
        for (std::size_t j = 0; j < i; ++j) {
            G.row(static_cast<Eigen::Index>(j)) = Q.G.row(V[j]);
            w(static_cast<Eigen::Index>(j)) = Q.w(V[j]);
        }
        G.row(static_cast<Eigen::Index>(i)) = -Q.G.row(V[i]);
        w(static_cast<Eigen::Index>(i)) = -Q.w(V[i]);
        Piece piece = with_rows(X, G, w);
        if (poly::centre_in_hyperplane(piece.G, piece.w, h, hw, box, nullptr) > tol) out.push_back(std::move(piece));
    }
    return out;
}

// Nothing feasible beyond g theta = w: max g theta over {A U - S theta <= b, theta in box} <= w.
bool on_feasibility_boundary(const MpQP& qp, const Eigen::RowVectorXd& g, double w) {
    const Eigen::Index n = qp.n_vars(), d = qp.n_params(), m = qp.n_rows();
    Eigen::MatrixXd G(m, n + d);
    G << qp.A, -qp.S;
    lp::Bounds bounds;  // U free, theta in the box
    bounds.lo.resize(n + d);
    bounds.hi.resize(n + d);
    bounds.lo << Eigen::VectorXd::Constant(n, -std::numeric_limits<double>::infinity()), qp.theta_box.lo;
    bounds.hi << Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity()), qp.theta_box.hi;
    Eigen::VectorXd c = Eigen::VectorXd::Zero(n + d);
    c.tail(d) = g.transpose();
    const lp::Result r = lp::maximize_exact(G, qp.b, poly::all_rows(m), c, bounds);
    return r.status == lp::Status::Optimal && r.value <= w + match_tol;
}

}  // namespace

CoverageCertificate coverage_certificate(const MpQP& qp, const Partition& part, double cover_tol, int threads) {
    const lp::Bounds box{qp.theta_box.lo, qp.theta_box.hi};
    std::vector<FacetRef> refs;
    for (std::size_t i = 0; i < part.regions.size(); ++i) {
        const CriticalRegion& r = part.regions[i];
        for (int f = 0; f < r.G.rows(); ++f) {
            if (r.source[f].kind == FacetSource::Box) continue;
            FacetRef ref;
            canonical(r.G.row(f).transpose(), r.w(f), ref.g, ref.w, ref.flipped);
            ref.region = i;
            ref.facet = f;
            refs.push_back(std::move(ref));
        }
    }
    std::sort(refs.begin(), refs.end(), [](const FacetRef& a, const FacetRef& b) { return a.w < b.w; });

    CoverageCertificate out;
    out.facets = refs.size();
    std::mutex mu;
    std::atomic<std::size_t> next{0};
    // Point-driven subtraction: take an open piece, find the twin containing its centre and
    // subtract that twin only. Twins that miss the piece are never touched, so a facet
    // covered facet-to-facet costs one subtraction, and pieces do not multiply.
    auto examine = [&](const FacetRef& ref) {
        const CriticalRegion& R = part.regions[ref.region];
        const Eigen::RowVectorXd h = R.G.row(ref.facet);
        const double hw = R.w(ref.facet);
        std::vector<Piece> twins;  // same canonical hyperplane, region on the other side
        auto lo = std::lower_bound(refs.begin(), refs.end(), ref.w - match_tol,
                                   [](const FacetRef& a, double v) { return a.w < v; });
        for (auto it = lo; it != refs.end() && it->w <= ref.w + match_tol; ++it)
            if (it->flipped != ref.flipped && (it->g - ref.g).cwiseAbs().maxCoeff() <= match_tol)
                twins.push_back(without_row(part.regions[it->region], it->facet));
        std::vector<Piece> open{without_row(R, ref.facet)};
        std::vector<char> used(twins.size(), 0);
        Eigen::VectorXd hole;
        bool uncovered = false;
        while (!open.empty() && !uncovered) {
            const Piece X = std::move(open.back());
            open.pop_back();
            Eigen::VectorXd centre;
            if (poly::centre_in_hyperplane(X.G, X.w, h, hw, box, &centre) <= cover_tol) continue;  // thinner than stated
            std::size_t t = 0;
            while (t < twins.size() && !((twins[t].G * centre - twins[t].w).array() <= match_tol).all()) ++t;
            if (t == twins.size()) {
                uncovered = true;
                hole = centre;
                break;
            }
            used[t] = 1;
            for (Piece& p : subtract(X, twins[t], h, hw, cover_tol, box)) open.push_back(std::move(p));
        }
        const bool boundary = uncovered && on_feasibility_boundary(qp, h, hw);
        const auto neighbours = std::count(used.begin(), used.end(), 1);
        std::lock_guard<std::mutex> lk(mu);
        if (!uncovered) {
            ++out.covered;
            if (neighbours > 1) ++out.facet_to_facet_failures;
        } else if (boundary) {
            ++out.feasibility_boundary;
        } else if (out.uncovered++ == 0) {
            out.first_hole = hole;
        }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < std::max(1, threads); ++t)
        pool.emplace_back([&] {
            for (std::size_t i; (i = next++) < refs.size();) examine(refs[i]);
        });
    for (auto& t : pool) t.join();
    return out;
}

}  // namespace empcc
