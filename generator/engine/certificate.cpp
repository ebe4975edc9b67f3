// Completeness and non-overlap certificate of a partition (see certify.hpp).
//
// Every non-box facet F of a region R is matched to the facets of other regions on the same
// hyperplane ("twins"). F is covered when one twin region contains all of F's vertices (the
// facet-to-facet case, no LP), else by subtracting twin facets from F piece by piece (LPs);
// what stays uncovered must lie on the boundary of the feasible set (exact LP, cached per
// hyperplane). Overlaps: facets on the same hyperplane and the same side must not overlap
// within it. Together with coverage this makes the number of regions containing a point
// constant along any generic path (each facet crossing leaves one region and enters one), so
// counting it at one interior point proves it is 1 everywhere in the (convex) feasible set.
#include "engine/certify.hpp"

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/parallel.hpp"
#include "numerics/lp.hpp"
#include "numerics/polytope.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <thread>
#include <tuple>
#include <unordered_map>

namespace empcc {

namespace {

constexpr double match_tol = 1e-9;    // twin facets agree to ~1e-13; this is the matching window
constexpr double vertex_tol = 1e-9;   // a vertex lies on / inside a row within this
constexpr double key_step = 1e-7;     // grid of the hyperplane hash (>> match_tol)
constexpr double law_tol = 1e-6;      // probe laws vs the exact optimiser, relative to max |b|, as the sampled check
constexpr double hole_probe_steps[] = {1e-8, 1e-10};  // across a hole's centre, theta units
constexpr double thin_overlap = 1e-10;  // regions overlapping less thickly than this do not count
// Overlapping regions whose optimisers differ by at most this (relative to 1 + |U|) over
// their common part describe one law twice; seen on the crane (c = 40 in 4 blocks): at most
// 1.05e-7 for |U| ~ 150, i.e. 7e-10.
constexpr double same_optimiser_tol = 1e-8;
constexpr double parallel_tol = 1e-7;  // a row's normal within this of h is constant on h
constexpr std::size_t max_vertex_subsets = 50000;  // C(34, 4): beyond, facets are checked by LPs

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

// The rows of p restricted to h x = hw: each row's normal projected onto h and rescaled to
// unit length, so distances within h are what the LPs measure. A row whose normal is
// (nearly) parallel to h is constant on h: dropped if it holds there, and if it fails the
// piece is empty (false). Twin facets carry such rows (the far side of a slab 1e-10 away):
// unprojected, subtracting them cut nothing measurable and the subtraction never ended.
bool in_plane(Piece& p, const Eigen::RowVectorXd& h, double hw) {
    Eigen::Index n = 0;
    for (Eigen::Index i = 0; i < p.G.rows(); ++i) {
        const double along = p.G.row(i).dot(h);
        const Eigen::RowVectorXd g = p.G.row(i) - along * h;
        const double norm = g.norm(), w = p.w(i) - along * hw;
        if (norm < parallel_tol) {
            if (w < -vertex_tol) return false;
            continue;
        }
        p.G.row(n) = g / norm;
        p.w(n++) = w / norm;
    }
    p.G.conservativeResize(n, Eigen::NoChange);
    p.w.conservativeResize(n);
    return true;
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
    poly::BoundingBox bb;
    bb.lo.resize(d);
    bb.hi.resize(d);
    for (Eigen::Index i = 0; i < d; ++i) {
        const Eigen::RowVectorXd e = Eigen::RowVectorXd::Unit(d, i);
        bb.hi(i) = max_in(X, h, hw, e, box);
        bb.lo(i) = -max_in(X, h, hw, -e, box);
    }
    std::vector<Eigen::Index> V;
    for (Eigen::Index k = 0; k < Q.G.rows(); ++k) {
        const Eigen::RowVectorXd q = Q.G.row(k);
        if (bb.max_of(q) > Q.w(k) + tol && max_in(X, h, hw, q, box) > Q.w(k) + tol) V.push_back(k);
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
        if (poly::centre_in_hyperplane(piece.G, piece.w, h, hw, box, nullptr, std::nullopt) > tol) out.push_back(std::move(piece));
    }
    return out;
}

// Nothing feasible beyond g theta = w: max g theta over {A U - S theta <= b, theta in box} <= w.
// max |U_a - U_b| over {G theta <= w} (the common part of regions a and b), relative to
// 1 + |U_a| at its centre c: 2n LPs.
double optimiser_gap(const LawSolver& laws, const CriticalRegion& a, const CriticalRegion& b, const Eigen::MatrixXd& G,
                     const Eigen::VectorXd& w, const Eigen::VectorXd& c, const lp::Bounds& box) {
    const AffineLaw la = laws(a.active), lb = laws(b.active);
    const Eigen::MatrixXd dK = la.K - lb.K;
    const Eigen::VectorXd dk = la.k - lb.k;
    double gap = 0;
    for (Eigen::Index i = 0; i < dK.rows(); ++i)
        for (const double sign : {1.0, -1.0}) {
            const lp::Result r = lp::maximize(G, w, poly::all_rows(G.rows()), sign * dK.row(i).transpose(), box);
            if (r.status != lp::Status::Optimal) return std::numeric_limits<double>::infinity();
            gap = std::max(gap, r.value + sign * dk(i));
        }
    return gap / (1 + (la.K * c + la.k).cwiseAbs().maxCoeff());
}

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
    // A feasible (U, theta) found beyond it in floating point and checked here settles "no"
    // without the exact LP (uncovered pieces next to missing regions are common).
    Eigen::VectorXd x;
    if (lp::maximizer_guess(G, qp.b, poly::all_rows(m), c, bounds, x) && g.dot(x.tail(d)) > w + match_tol &&
        ((G * x - qp.b).array() <= 0).all() && (x.tail(d).array() >= qp.theta_box.lo.array()).all() &&
        (x.tail(d).array() <= qp.theta_box.hi.array()).all())
        return false;
    const lp::Result r = lp::maximize_exact(G, qp.b, poly::all_rows(m), c, bounds);
    return r.status == lp::Status::Optimal && r.value <= w + match_tol;
}

// A facet's hyperplane in canonical orientation (largest normal entry positive), hashed on
// a grid; side says which way the region lies.
struct FacetRef {
    std::size_t region;
    int facet;
    bool flipped;  // region lies on g theta >= w of the canonical (g, w)
};

Eigen::VectorXd canonical(const CriticalRegion& r, int f, bool& flipped) {
    Eigen::VectorXd gw(r.G.cols() + 1);
    gw << r.G.row(f).transpose(), r.w(f);
    Eigen::Index lead = 0;
    gw.head(r.G.cols()).cwiseAbs().maxCoeff(&lead);
    flipped = gw(lead) < 0;
    return flipped ? Eigen::VectorXd(-gw) : gw;
}

std::uint64_t grid_key(const std::vector<long long>& cell) {
    Fnv1a h;
    for (long long c : cell) h.add(static_cast<std::uint64_t>(c));
    return h.h;
}

std::vector<long long> grid_cell(const Eigen::VectorXd& gw) {
    std::vector<long long> cell(static_cast<std::size_t>(gw.size()));
    for (Eigen::Index k = 0; k < gw.size(); ++k) cell[k] = std::llround(gw(k) / key_step);
    return cell;
}

class HyperplaneIndex {
public:
    explicit HyperplaneIndex(const Partition& part) : part_(part) {
        for (std::size_t i = 0; i < part.regions.size(); ++i)
            for (int f = 0; f < part.regions[i].G.rows(); ++f) {
                if (part.regions[i].source[f].kind == FacetSource::Box) continue;
                bool flipped = false;
                map_[grid_key(grid_cell(canonical(part.regions[i], f, flipped)))].push_back({i, f, flipped});
                facets_.push_back({i, f, flipped});
            }
    }
    const std::vector<FacetRef>& facets() const { return facets_; }

    // Every facet on the hyperplane of ref (within match_tol), ref excluded. Cells next to a
    // rounding boundary are probed on both sides.
    std::vector<FacetRef> on_same_hyperplane(const FacetRef& ref) const {
        bool flipped = false;
        const Eigen::VectorXd gw = canonical(part_.regions[ref.region], ref.facet, flipped);
        std::vector<std::vector<long long>> cells{{}};
        for (Eigen::Index k = 0; k < gw.size(); ++k) {
            const double a = gw(k) / key_step;
            const long long r = std::llround(a);
            const bool near_edge = std::abs(a - static_cast<double>(r)) > 0.4;
            const std::size_t n = cells.size();
            for (std::size_t c = 0; c < n; ++c) {
                if (near_edge) {
                    cells.push_back(cells[c]);
                    cells.back().push_back(a > static_cast<double>(r) ? r + 1 : r - 1);
                }
                cells[c].push_back(r);
            }
        }
        std::vector<FacetRef> out;
        for (const auto& cell : cells) {
            const auto it = map_.find(grid_key(cell));
            if (it == map_.end()) continue;
            for (const FacetRef& o : it->second) {
                if (o.region == ref.region && o.facet == ref.facet) continue;
                bool of = false;
                if ((canonical(part_.regions[o.region], o.facet, of) - gw).cwiseAbs().maxCoeff() <= match_tol)
                    out.push_back(o);
            }
        }
        return out;
    }

private:
    const Partition& part_;
    std::unordered_map<std::uint64_t, std::vector<FacetRef>> map_;
    std::vector<FacetRef> facets_;
};

// Columns of V on row f of the region (the facet's vertices).
Eigen::MatrixXd facet_vertices(const CriticalRegion& r, int f, const Eigen::MatrixXd& V) {
    std::vector<Eigen::Index> on;
    for (Eigen::Index k = 0; k < V.cols(); ++k)
        if (std::abs(r.G.row(f).dot(V.col(k)) - r.w(f)) <= vertex_tol) on.push_back(k);
    Eigen::MatrixXd out(V.rows(), static_cast<Eigen::Index>(on.size()));
    for (std::size_t i = 0; i < on.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = V.col(on[i]);
    return out;
}

bool all_inside(const CriticalRegion& r, const Eigen::MatrixXd& P) {
    return ((r.G * P).colwise() - r.w).maxCoeff() <= vertex_tol;
}

// Some row of r other than its facet f (on which all of P lies) has all points P on its far
// side or on it: within the hyperplane, the interiors are disjoint.
bool separated(const CriticalRegion& r, int f, const Eigen::MatrixXd& P) {
    const Eigen::VectorXd low = ((r.G * P).colwise() - r.w).rowwise().minCoeff();
    for (Eigen::Index i = 0; i < r.G.rows(); ++i)
        if (i != f && std::abs(r.G.row(i).dot(r.G.row(f))) < 1 - match_tol && low(i) >= -vertex_tol) return true;
    return false;
}

// Each hole is probed just across its centre by the exact QP (see certify.hpp): the probe
// must lie in a stored region whose law gives the exact optimiser. A region located by the
// exact optimal active set is tried first; under LICQ failure the exact solver may name
// another independent subset than the engine did, so then every region is scanned.
void probe_holes(const MpQP& qp, const QpOracle& oracle, const Partition& part, CoverageCertificate& out,
                 int threads) {
    std::unordered_map<std::vector<std::uint16_t>, std::size_t, ActiveSetHash> stored;
    for (std::size_t i = 0; i < part.regions.size(); ++i) stored.emplace(part.regions[i].active, i);
    const LawSolver laws(qp);
    const double tol = law_tol * std::max(1.0, qp.b.cwiseAbs().maxCoeff());
    const auto explains = [&](std::size_t r, const Eigen::VectorXd& theta, const Eigen::VectorXd& U) {
        if (!contains(part.regions[r], theta, vertex_tol)) return false;
        const AffineLaw law = laws(part.regions[r].active);
        return (law.K * theta + law.k - U).cwiseAbs().maxCoeff() <= tol;
    };
    std::mutex mu;
    parallel(threads, out.holes.size(), [&](std::size_t i) {
        const CoverageCertificate::Hole& hole = out.holes[i];
        const Eigen::VectorXd n = part.regions[hole.region].G.row(hole.facet).transpose();
        for (const double step : hole_probe_steps) {
            const Eigen::VectorXd theta = hole.point + step * n;
            // Outside the box there is nothing to cover: such holes hug the box
            // (centre within the step of it, at the certificate's resolution).
            if ((theta.array() < qp.theta_box.lo.array()).any() || (theta.array() > qp.theta_box.hi.array()).any())
                continue;
            const QpOutcome o = oracle.solve(qp, theta);
            if (o.status == QpStatus::Infeasible) continue;  // the hole lies on the feasibility boundary
            if (!o.optimal()) {  // nothing is known there: the hole stays unexplained
                std::lock_guard<std::mutex> lk(mu);
                ++out.probe_failures;
                break;
            }
            const QPSolution& s = o.solution;
            std::vector<std::uint16_t> W = s.optimal_active_set();
            const auto it = stored.find(W);
            bool found = it != stored.end() && explains(it->second, theta, s.U);
            for (std::size_t r = 0; r < part.regions.size() && !found; ++r) found = explains(r, theta, s.U);
            if (found) continue;
            std::lock_guard<std::mutex> lk(mu);
            ++out.missing;
            out.missing_active_sets.push_back(std::move(W));
            break;
        }
    });
    std::sort(out.missing_active_sets.begin(), out.missing_active_sets.end());
}

}  // namespace

CoverageCertificate coverage_certificate(const MpQP& qp, const QpOracle& oracle, const Partition& part, double cover_tol,
                                         int threads) {
    const auto t0 = std::chrono::steady_clock::now();
    const lp::Bounds box = poly::lp_bounds(qp.theta_box.lo, qp.theta_box.hi);
    const std::size_t nreg = part.regions.size();
    const int nthreads = std::max(1, threads);

    std::vector<Eigen::MatrixXd> V(nreg);
    std::vector<char> has_vertices(nreg, 0);
    parallel(nthreads, nreg, [&](std::size_t i) {
        has_vertices[i] = poly::vertices(part.regions[i].G, part.regions[i].w, vertex_tol, max_vertex_subsets, V[i]);
    });
    const HyperplaneIndex index(part);
    const LawSolver laws(qp);

    CoverageCertificate out;
    out.facets = index.facets().size();
    std::mutex mu;
    std::unordered_map<std::uint64_t, bool> boundary_cache;  // canonical hyperplane cell -> on the boundary
    auto boundary = [&](const FacetRef& ref) {
        bool flipped = false;
        std::vector<long long> cell = grid_cell(canonical(part.regions[ref.region], ref.facet, flipped));
        cell.push_back(flipped);
        const std::uint64_t key = grid_key(cell);
        {
            std::lock_guard<std::mutex> lk(mu);
            if (auto it = boundary_cache.find(key); it != boundary_cache.end()) return it->second;
        }
        const CriticalRegion& R = part.regions[ref.region];
        const bool on = on_feasibility_boundary(qp, R.G.row(ref.facet), R.w(ref.facet));
        std::lock_guard<std::mutex> lk(mu);
        boundary_cache.emplace(key, on);
        return on;
    };

    auto examine = [&](std::size_t k) {
        const FacetRef& ref = index.facets()[k];
        const CriticalRegion& R = part.regions[ref.region];
        const std::vector<FacetRef> same = index.on_same_hyperplane(ref);
        const Eigen::MatrixXd FV = has_vertices[ref.region] ? facet_vertices(R, ref.facet, V[ref.region])
                                                              : Eigen::MatrixXd(R.G.cols(), 0);
        const bool have_fv = FV.cols() >= R.G.cols();  // a (d-1)-polytope has at least d vertices
        // Same side: the facets must not overlap within the hyperplane (each pair once).
        std::size_t overlaps = 0, thin = 0, same_optimiser = 0;
        double gap_seen = 0;
        Eigen::VectorXd overlap_point;
        for (const FacetRef& o : same) {
            if (o.flipped != ref.flipped || o.region <= ref.region) continue;
            const CriticalRegion& O = part.regions[o.region];
            if (have_fv && separated(O, o.facet, FV)) continue;
            if (has_vertices[o.region]) {
                const Eigen::MatrixXd OV = facet_vertices(O, o.facet, V[o.region]);
                if (OV.cols() >= O.G.cols() && separated(R, ref.facet, OV)) continue;
            }
            Eigen::MatrixXd G(R.G.rows() + O.G.rows(), R.G.cols());
            Eigen::VectorXd w(G.rows()), c;
            G << R.G, O.G;
            w << R.w, O.w;
            Eigen::MatrixXd Gp;
            Eigen::VectorXd wp;
            poly::drop_row(G, w, ref.facet, Gp, wp);  // the shared hyperplane becomes the equality
            if (poly::centre_in_hyperplane(Gp, wp, R.G.row(ref.facet), R.w(ref.facet), box, &c, std::nullopt) <= cover_tol)
                continue;
            // The facets overlap within the hyperplane, so the regions overlap next to it;
            // how thick that common part is decides (slivers of radius ~1e-12 next to a
            // neighbour's facet are at the resolution of the rows).
            Eigen::VectorXd c4;
            if (poly::chebyshev(G, w, box, c4) <= thin_overlap) {
                ++thin;
                continue;
            }
            // Under LICQ failure several bases of one degenerate active set describe the one
            // optimiser (U* is unique): such an overlap is the same law twice, not a conflict.
            if (const double gap = optimiser_gap(laws, R, O, G, w, c4, box); gap <= same_optimiser_tol) {
                ++same_optimiser;
                gap_seen = std::max(gap_seen, gap);
                continue;
            }
            if (overlaps++ == 0) overlap_point = c;
        }
        // Other side: coverage.
        std::vector<FacetRef> twins;
        for (const FacetRef& o : same)
            if (o.flipped != ref.flipped) twins.push_back(o);
        // F inside a twin region: by F's vertices where known, else by an LP per row of the twin.
        const Piece F = without_row(R, ref.facet);
        const auto inside = [&](const CriticalRegion& N) {
            if (have_fv) return all_inside(N, FV);
            for (Eigen::Index k = 0; k < N.G.rows(); ++k)
                if (max_in(F, R.G.row(ref.facet), R.w(ref.facet), N.G.row(k), box) > N.w(k) + vertex_tol) return false;
            return true;
        };
        bool single = false;
        for (const FacetRef& t : twins)
            if (inside(part.regions[t.region])) {
                single = true;
                break;
            }
        bool uncovered = false, undecided = false;
        Eigen::VectorXd hole;
        std::size_t used_twins = single ? 1 : 0;
        if (!single) {
            const Eigen::RowVectorXd h = R.G.row(ref.facet);
            const double hw = R.w(ref.facet);
            std::vector<Piece> pieces;
            for (const FacetRef& t : twins) {
                Piece p = without_row(part.regions[t.region], t.facet);
                if (in_plane(p, h, hw)) pieces.push_back(std::move(p));
            }
            Piece X0 = F;
            in_plane(X0, h, hw);  // F is a facet: not empty on h
            std::vector<Piece> open{std::move(X0)};
            std::vector<char> used(pieces.size(), 0);
            // Point-driven subtraction: the twin containing an open piece's centre is
            // subtracted from it; twins that miss the piece are never touched. Each step
            // removes a twin's interior from a piece, so it ends; the cap is a safeguard.
            const std::size_t max_steps = 20 * (pieces.size() + 1);
            std::size_t steps = 0;
            while (!open.empty() && !uncovered) {
                if (++steps > max_steps) {
                    undecided = true;
                    break;
                }
                const Piece X = std::move(open.back());
                open.pop_back();
                Eigen::VectorXd centre;
                if (poly::centre_in_hyperplane(X.G, X.w, h, hw, box, &centre, std::nullopt) <= cover_tol) continue;
                std::size_t t = 0;
                while (t < pieces.size() && !((pieces[t].G * centre - pieces[t].w).array() <= match_tol).all()) ++t;
                if (t == pieces.size()) {
                    uncovered = true;
                    hole = centre;
                    break;
                }
                used[t] = 1;
                for (Piece& p : subtract(X, pieces[t], h, hw, cover_tol, box)) open.push_back(std::move(p));
            }
            used_twins = static_cast<std::size_t>(std::count(used.begin(), used.end(), 1));
        }
        const bool on_boundary = uncovered && boundary(ref);
        std::lock_guard<std::mutex> lk(mu);
        if (overlaps > 0 && out.overlapping_facets++ == 0) out.first_overlap = overlap_point;
        out.thin_overlaps += thin;
        out.same_optimiser_overlaps += same_optimiser;
        out.same_optimiser_gap = std::max(out.same_optimiser_gap, gap_seen);
        if (undecided) {
            ++out.undecided;
        } else if (!uncovered) {
            ++out.covered;
            if (used_twins > 1) ++out.facet_to_facet_failures;
        } else if (on_boundary) {
            ++out.feasibility_boundary;
        } else {
            ++out.uncovered;
            out.holes.push_back({hole, ref.region, ref.facet});
        }
    };
    parallel(nthreads, index.facets().size(), examine);
    std::sort(out.holes.begin(), out.holes.end(), [](const CoverageCertificate::Hole& a, const CoverageCertificate::Hole& b) {
        return std::tie(a.region, a.facet) < std::tie(b.region, b.facet);
    });

    probe_holes(qp, oracle, part, out, nthreads);

    // Multiplicity at the centre of the roundest region.
    if (nreg > 0) {
        std::size_t best = 0;
        for (std::size_t i = 1; i < nreg; ++i)
            if (part.regions[i].radius > part.regions[best].radius) best = i;
        out.probe = part.regions[best].center;
        for (const CriticalRegion& r : part.regions) out.multiplicity += contains(r, out.probe, vertex_tol);
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

CertifiedPartition solve_certified(const MpQP& qp, const QpOracle& oracle, const MpqpOptions& options, int max_rounds,
                                   double cover_tol) {
    CertifiedPartition out;
    out.partition = solve_mpqp(qp, oracle, options);
    const std::size_t first = out.partition.regions.size();
    if (out.partition.frontier > 0) return out;  // stopped by the time limit: nothing to certify
    out.certificate = coverage_certificate(qp, oracle, out.partition, cover_tol, options.threads);
    while (out.certificate.missing > 0 && out.repairs < max_rounds) {
        const std::size_t before = out.partition.regions.size();
        out.partition = extend_mpqp(qp, oracle, std::move(out.partition), out.certificate.missing_active_sets, options);
        ++out.repairs;
        out.certificate = coverage_certificate(qp, oracle, out.partition, cover_tol, options.threads);
        if (out.partition.regions.size() == before) break;  // nothing new: the certificate's verdict stands
    }
    out.repaired_regions = out.partition.regions.size() - first;
    return out;
}

Halfspaces feasible_set_facets(const MpQP& qp, const Partition& part) {
    // Hyperplane key -> the sides regions have facets on (a facet with a region across has
    // both), and one representative row.
    struct Plane {
        int sides = 0;  // bit 0: side +1 seen, bit 1: side -1 seen
        Eigen::RowVectorXd g;
        double w = 0;
    };
    std::map<std::uint64_t, Plane> planes;  // ordered: the same input gives the same rows
    for (const CriticalRegion& r : part.regions)
        for (Eigen::Index i = 0; i < r.G.rows(); ++i) {
            if (r.source[static_cast<std::size_t>(i)].kind == FacetSource::Box) continue;
            int side = 0;
            Plane& p = planes[poly::hyperplane_key(r.G.row(i), r.w(i), key_step, side)];
            if (p.sides == 0) {
                p.g = r.G.row(i);
                p.w = r.w(i);
            }
            p.sides |= side > 0 ? 1 : 2;
        }
    std::vector<const Plane*> lone;
    for (const auto& [key, p] : planes)
        if (p.sides != 3) lone.push_back(&p);
    std::vector<char> on(lone.size(), 0);
    parallel(2, lone.size(), [&](std::size_t i) { on[i] = on_feasibility_boundary(qp, lone[i]->g, lone[i]->w); });
    Halfspaces K;
    K.G.resize(std::count(on.begin(), on.end(), 1), qp.n_params());
    K.w.resize(K.G.rows());
    for (std::size_t i = 0, k = 0; i < lone.size(); ++i)
        if (on[i]) {
            K.G.row(static_cast<Eigen::Index>(k)) = lone[i]->g;
            K.w(static_cast<Eigen::Index>(k++)) = lone[i]->w;
        }
    return K;
}

}  // namespace empcc
