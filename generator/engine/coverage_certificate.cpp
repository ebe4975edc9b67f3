// Completeness and non-overlap certificate of a partition (see coverage_certificate.hpp).
//
// Every non-box facet F of a region R is matched to the facets of other regions on the same
// hyperplane ("twins"). F is covered when one twin region contains all of F's vertices (the
// facet-to-facet case, no LP), else by subtracting twin facets from F piece by piece (LPs);
// what stays uncovered must lie on the boundary of the feasible set (exact LP, cached per
// hyperplane). Overlaps: facets on the same hyperplane and the same side must not overlap
// within it. Together with coverage this makes the number of regions containing a point
// constant along any generic path (each facet crossing leaves one region and enters one), so
// counting it at one interior point proves it is 1 everywhere in the (convex) feasible set.
#include "engine/coverage_certificate.hpp"

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/parallel.hpp"
#include "numerics/hyperplane.hpp"
#include "numerics/lp.hpp"
#include "numerics/polytope.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <tuple>
#include <unordered_map>

namespace empcc {

namespace {

// ---- pieces of a facet's hyperplane ----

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
// parallel to h's (tol.parallel) is constant on h: dropped if it holds there, and if it fails
// the piece is empty (false). Twin facets carry such rows (the far side of a slab 1e-10
// away): unprojected, subtracting them cuts nothing measurable and never ends.
bool in_plane(Piece& p, const Eigen::RowVectorXd& h, double hw, const Tolerances& tol) {
    Eigen::Index n = 0;
    for (Eigen::Index i = 0; i < p.G.rows(); ++i) {
        const double along = p.G.row(i).dot(h);
        const Eigen::RowVectorXd g = p.G.row(i) - along * h;
        const double norm = g.norm(), w = p.w(i) - along * hw;
        if (norm < tol.parallel) {
            if (w < -tol.vertex) return false;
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

// Bounding box of X within h (2d LPs): it screens out most rows of a subtrahend without an
// LP of their own.
poly::BoundingBox bounding_box_in(const Piece& X, const Eigen::RowVectorXd& h, double hw, const lp::Bounds& box) {
    const Eigen::Index d = X.G.cols();
    poly::BoundingBox bb;
    bb.lo.resize(d);
    bb.hi.resize(d);
    for (Eigen::Index i = 0; i < d; ++i) {
        const Eigen::RowVectorXd e = Eigen::RowVectorXd::Unit(d, i);
        bb.hi(i) = max_in(X, h, hw, e, box);
        bb.lo(i) = -max_in(X, h, hw, -e, box);
    }
    return bb;
}

// The rows of Q that cut X by more than tol (the others hold on all of X), in order.
std::vector<Eigen::Index> cutting_rows(const Piece& X, const Piece& Q, const Eigen::RowVectorXd& h, double hw,
                                       double tol, const lp::Bounds& box) {
    const poly::BoundingBox bb = bounding_box_in(X, h, hw, box);
    std::vector<Eigen::Index> V;
    for (Eigen::Index k = 0; k < Q.G.rows(); ++k) {
        const Eigen::RowVectorXd q = Q.G.row(k);
        if (bb.max_of(q) > Q.w(k) + tol && max_in(X, h, hw, q, box) > Q.w(k) + tol) V.push_back(k);
    }
    return V;
}

// X minus Q (both in h). With V the rows of Q that cut X, X \ Q is the union over k in V of
// X ∩ {q_k >= c_k} ∩ {q_j <= c_j, j in V before k}: disjoint pieces, kept when their
// in-facet inradius exceeds tol.
std::vector<Piece> subtract(const Piece& X, const Piece& Q, const Eigen::RowVectorXd& h, double hw, double tol,
                            const lp::Bounds& box) {
    const std::vector<Eigen::Index> V = cutting_rows(X, Q, h, hw, tol, box);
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
        if (poly::centre_in_hyperplane(piece.G, piece.w, h, hw, box, nullptr, std::nullopt) > tol)
            out.push_back(std::move(piece));
    }
    return out;
}

// ---- laws and the feasible set ----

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

// The feasible pairs (U, theta): A U - S theta <= b, U free, theta in the box.
struct FeasibilityLp {
    Eigen::MatrixXd G;
    lp::Bounds bounds;
};

FeasibilityLp feasibility_lp(const MpQP& qp) {
    const Eigen::Index n = qp.n_vars(), d = qp.n_params();
    FeasibilityLp f;
    f.G.resize(qp.n_rows(), n + d);
    f.G << qp.A, -qp.S;
    f.bounds.lo.resize(n + d);
    f.bounds.hi.resize(n + d);
    f.bounds.lo << Eigen::VectorXd::Constant(n, -std::numeric_limits<double>::infinity()), qp.theta_box.lo;
    f.bounds.hi << Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity()), qp.theta_box.hi;
    return f;
}

// A feasible (U, theta) with g theta > limit, found in floating point and checked exactly
// here: it settles "not on the boundary" without the exact LP (uncovered pieces next to
// missing regions are common).
bool feasible_beyond(const MpQP& qp, const FeasibilityLp& f, const Eigen::VectorXd& c, const Eigen::RowVectorXd& g,
                     double limit) {
    const Eigen::Index d = qp.n_params();
    Eigen::VectorXd x;
    return lp::maximizer_guess(f.G, qp.b, poly::all_rows(qp.n_rows()), c, f.bounds, x) && g.dot(x.tail(d)) > limit &&
           ((f.G * x - qp.b).array() <= 0).all() && (x.tail(d).array() >= qp.theta_box.lo.array()).all() &&
           (x.tail(d).array() <= qp.theta_box.hi.array()).all();
}

// Nothing feasible beyond g theta = w (within `within`): max g theta over the feasible pairs
// (U, theta) <= w, by the exact LP.
bool on_feasibility_boundary(const MpQP& qp, const Eigen::RowVectorXd& g, double w, double within) {
    const FeasibilityLp f = feasibility_lp(qp);
    Eigen::VectorXd c = Eigen::VectorXd::Zero(qp.n_vars() + qp.n_params());
    c.tail(qp.n_params()) = g.transpose();
    if (feasible_beyond(qp, f, c, g, w + within)) return false;
    const lp::Result r = lp::maximize_exact(f.G, qp.b, poly::all_rows(qp.n_rows()), c, f.bounds);
    return r.status == lp::Status::Optimal && r.value <= w + within;
}

// ---- the facet index ----

// A facet of a region; flipped says which way the region lies (hyperplane::canonical).
struct FacetRef {
    std::size_t region;
    int facet;
    bool flipped;  // region lies on g theta >= w of the canonical (g, w)
};

class HyperplaneIndex {
  public:
    HyperplaneIndex(const Partition& part, const Tolerances& tol) : part_(part), index_(tol.plane_key, tol.same_plane) {
        for (std::size_t i = 0; i < part.regions.size(); ++i)
            for (int f = 0; f < part.regions[i].G.rows(); ++f) {
                if (part.regions[i].source[f].kind == FacetSource::Box) continue;
                int side = 0;
                hyperplane::canonical(part.regions[i].G.row(f), part.regions[i].w(f), side);
                index_.add(part.regions[i].G.row(f), part.regions[i].w(f), {i, f, side < 0});
                facets_.push_back({i, f, side < 0});
            }
    }
    const std::vector<FacetRef>& facets() const { return facets_; }

    // Every facet on the hyperplane of ref (within tol.same_plane), ref excluded.
    std::vector<FacetRef> on_same_hyperplane(const FacetRef& ref) const {
        const CriticalRegion& R = part_.regions[ref.region];
        std::vector<FacetRef> out;
        index_.on(R.G.row(ref.facet), R.w(ref.facet), [&](const FacetRef& o, bool) {
            if (!(o.region == ref.region && o.facet == ref.facet)) out.push_back(o);
        });
        return out;
    }

  private:
    const Partition& part_;
    hyperplane::Index<FacetRef> index_;
    std::vector<FacetRef> facets_;
};

// ---- vertices ----

// The vertices of every region (columns), where enumeration within tol.max_vertex_subsets
// succeeded (known).
struct RegionVertices {
    std::vector<Eigen::MatrixXd> V;
    std::vector<char> known;
};

RegionVertices region_vertices(const Partition& part, const Tolerances& tol, int threads) {
    const std::size_t n = part.regions.size();
    RegionVertices rv{std::vector<Eigen::MatrixXd>(n), std::vector<char>(n, 0)};
    parallel(threads, n, [&](std::size_t i) {
        rv.known[i] = poly::vertices(part.regions[i].G, part.regions[i].w, tol.vertex, tol.max_vertex_subsets, rv.V[i]);
    });
    return rv;
}

// Columns of V on row f of the region (the facet's vertices).
Eigen::MatrixXd facet_vertices(const CriticalRegion& r, int f, const Eigen::MatrixXd& V, double vertex_tol) {
    std::vector<Eigen::Index> on;
    for (Eigen::Index k = 0; k < V.cols(); ++k)
        if (std::abs(r.G.row(f).dot(V.col(k)) - r.w(f)) <= vertex_tol) on.push_back(k);
    Eigen::MatrixXd out(V.rows(), static_cast<Eigen::Index>(on.size()));
    for (std::size_t i = 0; i < on.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = V.col(on[i]);
    return out;
}

bool all_inside(const CriticalRegion& r, const Eigen::MatrixXd& P, double vertex_tol) {
    return ((r.G * P).colwise() - r.w).maxCoeff() <= vertex_tol;
}

// Some row of r other than its facet f (on which all of P lies) has all points P on its far
// side or on it: within the hyperplane, the interiors are disjoint.
bool separated(const CriticalRegion& r, int f, const Eigen::MatrixXd& P, const Tolerances& tol) {
    const Eigen::VectorXd low = ((r.G * P).colwise() - r.w).rowwise().minCoeff();
    for (Eigen::Index i = 0; i < r.G.rows(); ++i)
        if (i != f && std::abs(r.G.row(i).dot(r.G.row(f))) < 1 - tol.same_plane && low(i) >= -tol.vertex) return true;
    return false;
}

// ---- per-facet classification ----

// One non-box facet under examination: row ref.facet of region R, on the hyperplane
// h x = hw, with the facets of other regions on that hyperplane and its vertices (known when
// there are at least d: a (d-1)-polytope has that many).
struct Facet {
    FacetRef ref;
    const CriticalRegion& R;
    Eigen::RowVectorXd h;
    double hw;
    std::vector<FacetRef> same;
    Eigen::MatrixXd vertices;
    bool have_vertices;
};

// The facet's same-side overlaps with other regions, each pair once.
struct Overlaps {
    std::size_t conflicts = 0, thin = 0, same_optimiser = 0;
    double gap = 0;  // the largest same-optimiser gap
    Eigen::VectorXd point;  // in the first conflict, on the hyperplane
};
enum class Overlap { None, Thin, SameOptimiser, Conflict };

// Whether the region across the facet is there: all of it covered, on the boundary of the
// feasible set, a hole (at point `hole`), or undecided (the subtraction's step cap).
struct Coverage {
    enum Kind { Covered, Boundary, Hole, Undecided } kind = Covered;
    std::size_t used_twins = 0;  // twins a covered facet needed
    Eigen::VectorXd hole;
};

class FacetExaminer {
  public:
    FacetExaminer(const MpQP& qp, const Partition& part, const Tolerances& tol, int threads, CoverageCertificate& out)
        : qp_(qp),
          part_(part),
          tol_(tol),
          box_(poly::lp_bounds(qp.theta_box.lo, qp.theta_box.hi)),
          vertices_(region_vertices(part, tol, threads)),
          index_(part, tol),
          laws_(qp),
          out_(out) {}

    const std::vector<FacetRef>& facets() const { return index_.facets(); }

    void examine(std::size_t k) {
        const Facet F = facet(index_.facets()[k]);
        const Overlaps ov = overlaps(F);
        record(F, ov, coverage(F));
    }

  private:
    Eigen::MatrixXd vertices_on(const FacetRef& ref) const {
        const CriticalRegion& R = part_.regions[ref.region];
        return vertices_.known[ref.region] ? facet_vertices(R, ref.facet, vertices_.V[ref.region], tol_.vertex)
                                           : Eigen::MatrixXd(R.G.cols(), 0);
    }

    Facet facet(const FacetRef& ref) const {
        const CriticalRegion& R = part_.regions[ref.region];
        Facet F{ref, R, R.G.row(ref.facet), R.w(ref.facet), index_.on_same_hyperplane(ref), vertices_on(ref), false};
        F.have_vertices = F.vertices.cols() >= R.G.cols();
        return F;
    }

    // ---- overlaps: facets on the same side must not overlap within the hyperplane ----

    Overlaps overlaps(const Facet& F) const {
        Overlaps ov;
        for (const FacetRef& o : F.same) {
            if (o.flipped != F.ref.flipped || o.region <= F.ref.region) continue;
            double gap = 0;
            Eigen::VectorXd point;
            switch (classify_overlap(F, o, gap, point)) {
                case Overlap::None:
                    break;
                case Overlap::Thin:
                    ++ov.thin;
                    break;
                case Overlap::SameOptimiser:
                    ++ov.same_optimiser;
                    ov.gap = std::max(ov.gap, gap);
                    break;
                case Overlap::Conflict:
                    if (ov.conflicts++ == 0) ov.point = point;
                    break;
            }
        }
        return ov;
    }

    // Some row of either facet has all of the other's vertices on its far side.
    bool apart_by_vertices(const Facet& F, const FacetRef& o) const {
        const CriticalRegion& O = part_.regions[o.region];
        if (F.have_vertices && separated(O, o.facet, F.vertices, tol_)) return true;
        const Eigen::MatrixXd OV = vertices_on(o);
        return OV.cols() >= O.G.cols() && separated(F.R, F.ref.facet, OV, tol_);
    }

    Overlap classify_overlap(const Facet& F, const FacetRef& o, double& gap, Eigen::VectorXd& point) const {
        if (apart_by_vertices(F, o)) return Overlap::None;
        const CriticalRegion& O = part_.regions[o.region];
        Eigen::MatrixXd G(F.R.G.rows() + O.G.rows(), F.R.G.cols());
        Eigen::VectorXd w(G.rows());
        G << F.R.G, O.G;
        w << F.R.w, O.w;
        Eigen::MatrixXd Gp;
        Eigen::VectorXd wp;
        poly::drop_row(G, w, F.ref.facet, Gp, wp);  // the shared hyperplane becomes the equality
        if (poly::centre_in_hyperplane(Gp, wp, F.h, F.hw, box_, &point, std::nullopt) <= tol_.cover)
            return Overlap::None;
        // The facets overlap within the hyperplane, so the regions overlap next to it; how
        // thick that common part is decides (slivers of radius ~1e-12 next to a neighbour's
        // facet are at the resolution of the rows).
        Eigen::VectorXd centre;
        if (poly::chebyshev(G, w, box_, centre) <= tol_.thin_overlap) return Overlap::Thin;
        // Under LICQ failure several bases of one degenerate active set describe the one
        // optimiser (U* is unique): such an overlap is the same law twice, not a conflict.
        gap = optimiser_gap(laws_, F.R, O, G, w, centre, box_);
        return gap <= tol_.same_optimiser ? Overlap::SameOptimiser : Overlap::Conflict;
    }

    // ---- coverage: the regions across must cover the facet ----

    Coverage coverage(const Facet& F) {
        std::vector<FacetRef> twins;
        for (const FacetRef& o : F.same)
            if (o.flipped != F.ref.flipped) twins.push_back(o);
        const Piece P = without_row(F.R, F.ref.facet);
        Coverage c;
        for (const FacetRef& t : twins)
            if (inside(F, P, part_.regions[t.region])) {
                c.used_twins = 1;
                return c;
            }
        c = subtract_twins(F, P, twins);
        if (c.kind == Coverage::Hole && on_boundary(F.ref)) c.kind = Coverage::Boundary;
        return c;
    }

    // F (P: its region's other rows) inside the region N: by F's vertices where known, else
    // by an LP per row of N.
    bool inside(const Facet& F, const Piece& P, const CriticalRegion& N) const {
        if (F.have_vertices) return all_inside(N, F.vertices, tol_.vertex);
        for (Eigen::Index k = 0; k < N.G.rows(); ++k)
            if (max_in(P, F.h, F.hw, N.G.row(k), box_) > N.w(k) + tol_.vertex) return false;
        return true;
    }

    std::vector<Piece> twin_pieces(const Facet& F, const std::vector<FacetRef>& twins) const {
        std::vector<Piece> pieces;
        for (const FacetRef& t : twins) {
            Piece p = without_row(part_.regions[t.region], t.facet);
            if (in_plane(p, F.h, F.hw, tol_)) pieces.push_back(std::move(p));
        }
        return pieces;
    }

    // The first piece containing the point (pieces.size() if none does).
    std::size_t piece_containing(const std::vector<Piece>& pieces, const Eigen::VectorXd& x) const {
        std::size_t t = 0;
        while (t < pieces.size() && !((pieces[t].G * x - pieces[t].w).array() <= tol_.same_plane).all()) ++t;
        return t;
    }

    // Point-driven subtraction: the twin containing an open piece's centre is subtracted from
    // it; twins that miss the piece are never touched. Each step removes a twin's interior
    // from a piece, so it ends; the cap is a safeguard.
    Coverage subtract_twins(const Facet& F, const Piece& P, const std::vector<FacetRef>& twins) const {
        const std::vector<Piece> pieces = twin_pieces(F, twins);
        Piece X0 = P;
        in_plane(X0, F.h, F.hw, tol_);  // F is a facet: not empty on h
        std::vector<Piece> open{std::move(X0)};
        std::vector<char> used(pieces.size(), 0);
        const std::size_t max_steps = 20 * (pieces.size() + 1);
        Coverage c;
        for (std::size_t steps = 1; !open.empty(); ++steps) {
            if (steps > max_steps) {
                c.kind = Coverage::Undecided;
                break;
            }
            const Piece X = std::move(open.back());
            open.pop_back();
            Eigen::VectorXd centre;
            if (poly::centre_in_hyperplane(X.G, X.w, F.h, F.hw, box_, &centre, std::nullopt) <= tol_.cover) continue;
            const std::size_t t = piece_containing(pieces, centre);
            if (t == pieces.size()) {
                c.kind = Coverage::Hole;
                c.hole = centre;
                break;
            }
            used[t] = 1;
            for (Piece& p : subtract(X, pieces[t], F.h, F.hw, tol_.cover, box_)) open.push_back(std::move(p));
        }
        c.used_twins = static_cast<std::size_t>(std::count(used.begin(), used.end(), 1));
        return c;
    }

    // The facet's hyperplane on the boundary of the feasible set, cached per canonical
    // hyperplane cell and side.
    bool on_boundary(const FacetRef& ref) {
        const CriticalRegion& R = part_.regions[ref.region];
        int side = 0;
        Fnv1a cell;
        cell.add(hyperplane::key(R.G.row(ref.facet), R.w(ref.facet), tol_.plane_key, side));
        cell.add(static_cast<std::uint64_t>(side > 0));
        const std::uint64_t key = cell.h;
        {
            std::lock_guard<std::mutex> lk(mu_);
            if (auto it = boundary_cache_.find(key); it != boundary_cache_.end()) return it->second;
        }
        const bool on = on_feasibility_boundary(qp_, R.G.row(ref.facet), R.w(ref.facet), tol_.same_plane);
        std::lock_guard<std::mutex> lk(mu_);
        boundary_cache_.emplace(key, on);
        return on;
    }

    void record(const Facet& F, const Overlaps& ov, const Coverage& c) {
        std::lock_guard<std::mutex> lk(mu_);
        if (ov.conflicts > 0 && out_.overlapping_facets++ == 0) out_.first_overlap = ov.point;
        out_.thin_overlaps += ov.thin;
        out_.same_optimiser_overlaps += ov.same_optimiser;
        out_.same_optimiser_gap = std::max(out_.same_optimiser_gap, ov.gap);
        switch (c.kind) {
            case Coverage::Undecided:
                ++out_.undecided;
                break;
            case Coverage::Covered:
                ++out_.covered;
                if (c.used_twins > 1) ++out_.facet_to_facet_failures;
                break;
            case Coverage::Boundary:
                ++out_.feasibility_boundary;
                break;
            case Coverage::Hole:
                ++out_.uncovered;
                out_.holes.push_back({c.hole, F.ref.region, F.ref.facet});
                break;
        }
    }

    const MpQP& qp_;
    const Partition& part_;
    const Tolerances& tol_;
    const lp::Bounds box_;
    const RegionVertices vertices_;
    const HyperplaneIndex index_;
    const LawSolver laws_;
    CoverageCertificate& out_;
    std::mutex mu_;  // guards out_ and the cache
    std::unordered_map<std::uint64_t, bool> boundary_cache_;  // canonical hyperplane cell -> on the boundary
};

// Every facet examined in parallel; the holes in (region, facet) order, whatever the threads'
// timing.
void examine_facets(const MpQP& qp, const Partition& part, const Tolerances& tol, int threads,
                    CoverageCertificate& out) {
    FacetExaminer examiner(qp, part, tol, threads, out);
    out.facets = examiner.facets().size();
    parallel(threads, out.facets, [&](std::size_t k) { examiner.examine(k); });
    std::sort(out.holes.begin(), out.holes.end(),
              [](const CoverageCertificate::Hole& a, const CoverageCertificate::Hole& b) {
                  return std::tie(a.region, a.facet) < std::tie(b.region, b.facet);
              });
}

// ---- the hole probes ----

// Each hole is probed just across its centre by the exact QP (see certify.hpp): the probe
// must lie in a stored region whose law gives the exact optimiser. A region located by the
// exact optimal active set is tried first; under LICQ failure the exact solver may name
// another independent subset than the engine did, so then every region is scanned.
class HoleProbe {
  public:
    enum class Verdict { Explained, Missing, Failed };

    HoleProbe(const MpQP& qp, const QpOracle& oracle, const Partition& part, const Tolerances& tol)
        : qp_(qp), oracle_(oracle), part_(part), tol_(tol), laws_(qp), law_tol_(law_match_tolerance(qp, tol)) {
        for (std::size_t i = 0; i < part.regions.size(); ++i) stored_.emplace(part.regions[i].active, i);
    }

    // The first probe that fails or finds a region missing decides (W: the optimal active set
    // there); outside the box there is nothing to cover (such holes hug the box: centre within
    // the step of it, at the certificate's resolution), and an infeasible probe lies on the
    // feasibility boundary.
    Verdict probe(const CoverageCertificate::Hole& hole, std::vector<std::uint16_t>& W) const {
        const Eigen::VectorXd n = part_.regions[hole.region].G.row(hole.facet).transpose();
        for (const double step : Tolerances::hole_probe_steps) {
            const Eigen::VectorXd theta = hole.point + step * n;
            if (!in_box(theta)) continue;
            const QpOutcome o = oracle_.solve(qp_, theta);
            if (o.status == QpStatus::Infeasible) continue;
            if (!o.optimal()) return Verdict::Failed;  // nothing is known there
            W = o.solution.optimal_active_set();
            if (!explained(W, theta, o.solution.U)) return Verdict::Missing;
        }
        return Verdict::Explained;
    }

  private:
    bool in_box(const Eigen::VectorXd& theta) const {
        return !((theta.array() < qp_.theta_box.lo.array()).any() || (theta.array() > qp_.theta_box.hi.array()).any());
    }

    bool explained(const std::vector<std::uint16_t>& W, const Eigen::VectorXd& theta, const Eigen::VectorXd& U) const {
        const auto it = stored_.find(W);
        if (it != stored_.end() && explains(it->second, theta, U)) return true;
        for (std::size_t r = 0; r < part_.regions.size(); ++r)
            if (explains(r, theta, U)) return true;
        return false;
    }

    bool explains(std::size_t r, const Eigen::VectorXd& theta, const Eigen::VectorXd& U) const {
        if (!contains(part_.regions[r], theta, tol_.vertex)) return false;
        const AffineLaw law = laws_(part_.regions[r].active);
        return (law.K * theta + law.k - U).cwiseAbs().maxCoeff() <= law_tol_;
    }

    const MpQP& qp_;
    const QpOracle& oracle_;
    const Partition& part_;
    const Tolerances& tol_;
    const LawSolver laws_;
    const double law_tol_;  // law_match_tolerance, as the sampled check
    std::unordered_map<std::vector<std::uint16_t>, std::size_t, ActiveSetHash> stored_;
};

void probe_holes(const MpQP& qp, const QpOracle& oracle, const Partition& part, const Tolerances& tol, int threads,
                 CoverageCertificate& out) {
    const HoleProbe prober(qp, oracle, part, tol);
    std::mutex mu;
    parallel(threads, out.holes.size(), [&](std::size_t i) {
        std::vector<std::uint16_t> W;
        const HoleProbe::Verdict v = prober.probe(out.holes[i], W);
        if (v == HoleProbe::Verdict::Explained) return;
        std::lock_guard<std::mutex> lk(mu);
        if (v == HoleProbe::Verdict::Failed) {
            ++out.probe_failures;
            return;
        }
        ++out.missing;
        out.missing_active_sets.push_back(std::move(W));
    });
    std::sort(out.missing_active_sets.begin(), out.missing_active_sets.end());
}

// The multiplicity: regions containing the centre of the roundest region.
void count_at_probe(const Partition& part, const Tolerances& tol, CoverageCertificate& out) {
    if (part.regions.empty()) return;
    std::size_t best = 0;
    for (std::size_t i = 1; i < part.regions.size(); ++i)
        if (part.regions[i].radius > part.regions[best].radius) best = i;
    out.probe = part.regions[best].center;
    for (const CriticalRegion& r : part.regions) out.multiplicity += contains(r, out.probe, tol.vertex);
}

// ---- the feasible set ----

// A hyperplane of the partition's facets: the sides regions have facets on (a facet with a
// region across has both), and one representative row.
struct Plane {
    int sides = 0;  // bit 0: a facet on the side of (g, w) seen, bit 1: one on the other
    Eigen::RowVectorXd g;
    double w = 0;
};

// The planes of the partition's non-box facets (one per hyperplane within same_plane), in order
// of first appearance: the same input gives the same rows.
std::vector<Plane> facet_planes(const Partition& part) {
    std::vector<Plane> planes;
    hyperplane::Index<std::size_t> index(part.tolerances.plane_key, part.tolerances.same_plane);
    for (const CriticalRegion& r : part.regions)
        for (Eigen::Index i = 0; i < r.G.rows(); ++i) {
            if (r.source[static_cast<std::size_t>(i)].kind == FacetSource::Box) continue;
            std::size_t at = planes.size();
            bool same_side = true;
            index.on(r.G.row(i), r.w(i), [&](std::size_t k, bool same) {
                if (at == planes.size()) {
                    at = k;
                    same_side = same;
                }
            });
            if (at == planes.size()) {
                planes.push_back({0, r.G.row(i), r.w(i)});
                index.add(r.G.row(i), r.w(i), at);
            }
            planes[at].sides |= same_side ? 1 : 2;
        }
    return planes;
}

}  // namespace

CoverageCertificate coverage_certificate(const MpQP& qp, const QpOracle& oracle, const Partition& part,
                                         const Tolerances& tol, int threads) {
    const auto t0 = std::chrono::steady_clock::now();
    const int nthreads = std::max(1, threads);
    CoverageCertificate out;
    examine_facets(qp, part, tol, nthreads, out);
    probe_holes(qp, oracle, part, tol, nthreads, out);
    count_at_probe(part, tol, out);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

CertifiedPartition solve_certified(const MpQP& qp, const QpOracle& oracle, const MpqpOptions& options, int max_rounds) {
    CertifiedPartition out;
    out.partition = solve_mpqp(qp, oracle, options);
    const std::size_t first = out.partition.regions.size();
    if (out.partition.frontier > 0) return out;  // stopped by the time limit: nothing to certify
    out.certificate = coverage_certificate(qp, oracle, out.partition, options.tol, options.threads);
    while (out.certificate.missing > 0 && out.repairs < max_rounds) {
        const std::size_t before = out.partition.regions.size();
        out.partition = extend_mpqp(qp, oracle, std::move(out.partition), out.certificate.missing_active_sets, options);
        ++out.repairs;
        out.certificate = coverage_certificate(qp, oracle, out.partition, options.tol, options.threads);
        if (out.partition.regions.size() == before) break;  // nothing new: the certificate's verdict stands
    }
    out.repaired_regions = out.partition.regions.size() - first;
    return out;
}

bool certified(const Partition& part, const CoverageCertificate& c) { return part.frontier == 0 && c.passed(); }

Halfspaces feasible_set_facets(const MpQP& qp, const Partition& part, int threads) {
    const std::vector<Plane> planes = facet_planes(part);
    std::vector<const Plane*> lone;  // planes with regions on one side only
    for (const Plane& p : planes)
        if (p.sides != 3) lone.push_back(&p);
    std::vector<char> on(lone.size(), 0);
    parallel(std::max(1, threads), lone.size(), [&](std::size_t i) {
        on[i] = on_feasibility_boundary(qp, lone[i]->g, lone[i]->w, part.tolerances.same_plane);
    });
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
