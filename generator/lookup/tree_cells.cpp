#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/parallel.hpp"
#include "lookup/tree_steps.hpp"
#include "numerics/hyperplane.hpp"
#include "numerics/polytope.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace empcc::tree_steps {

namespace {

// G theta <= w: r's rows, the path's, then h's if given (r n {path} n {h}).
void in_cell(const LawRegion& r, const Path& path, const std::optional<Hyperplane>& h, Eigen::MatrixXd& G,
             Eigen::VectorXd& w) {
    const Eigen::Index m = r.G.rows(), k = static_cast<Eigen::Index>(path.size()), e = h ? 1 : 0;
    G.resize(m + k + e, r.G.cols());
    w.resize(G.rows());
    G.topRows(m) = r.G;
    w.head(m) = r.w;
    for (Eigen::Index i = 0; i < k; ++i) {
        G.row(m + i) = path[static_cast<std::size_t>(i)].a;
        w(m + i) = path[static_cast<std::size_t>(i)].b;
    }
    if (h) {
        G.row(m + k) = h->a;
        w(m + k) = h->b;
    }
}

}  // namespace

void sort_by_region(Members& R) {
    std::sort(R.begin(), R.end(), [](const Member& a, const Member& b) { return a.region < b.region; });
}

int PlaneStore::index(std::vector<Hyperplane>& planes, const Hyperplane& h) {
    int found = -1;
    ids_.on(h.a, h.b, [&](int i, bool same_side) {
        if (same_side && found < 0) found = i;
    });
    if (found >= 0) return found;
    planes.push_back(h);
    ids_.add(h.a, h.b, static_cast<int>(planes.size()) - 1);
    return static_cast<int>(planes.size()) - 1;
}

CellGeometry::CellGeometry(const FirstMovePartition& p, const TreeOptions& opt)
    : p_(p), tol_(opt.tol), bounds_{p.box.lo, p.box.hi}, hulls_(p.regions.size()) {
    parallel(opt.threads, p.regions.size(), [&](std::size_t i) { hulls_[i] = hull_points(p.regions[i]); });
    mark_law_boundaries();
}

Members CellGeometry::all_members() const {
    Members all;
    for (std::size_t i = 0; i < p_.regions.size(); ++i)
        if (hulls_[i].cols() > 0) all.push_back({static_cast<int>(i), p_.regions[i].center, p_.regions[i].radius});
    return all;
}

// Points whose convex hull contains the region: its vertices, or where there are too many
// subsystems to enumerate them, the corners of its bounding box in the parameter box; none
// if no part of it lies in the box.
Eigen::MatrixXd CellGeometry::hull_points(const LawRegion& r) const {
    Eigen::MatrixXd V;
    if (poly::vertices(r.G, r.w, tol_.vertex, tol_.max_vertex_subsets, V) && V.cols() > 0) {
        const bool inside = (V.rowwise().minCoeff() - p_.box.lo).minCoeff() >= 0 &&
                            (p_.box.hi - V.rowwise().maxCoeff()).minCoeff() >= 0;
        if (!inside && outside_box(r)) V.resize(r.G.cols(), 0);
        return V;
    }
    const Eigen::MatrixXd corners = bounding_box_corners(r);
    return corners.cols() > 0 ? corners : V;
}

// No part of r with an interior lies in the parameter box.
bool CellGeometry::outside_box(const LawRegion& r) const {
    Eigen::VectorXd centre;
    return poly::chebyshev(r.G, r.w, bounds_, centre) < 0;
}

// The 2^d corners of r's bounding box in the parameter box (none if r misses the box).
Eigen::MatrixXd CellGeometry::bounding_box_corners(const LawRegion& r) const {
    const poly::BoundingBox box = poly::bounding_box(r.G, r.w, bounds_);
    if (!box.valid) {
        if (outside_box(r)) return Eigen::MatrixXd();
        throw NumericalError("tree: no bounding box for a region (LP failed)");
    }
    const Eigen::Index d = r.G.cols();
    Eigen::MatrixXd V(d, Eigen::Index(1) << d);
    for (Eigen::Index c = 0; c < V.cols(); ++c)
        for (Eigen::Index i = 0; i < d; ++i) V(i, c) = (c >> i) & 1 ? box.hi(i) : box.lo(i);
    return V;
}

// A facet whose regions across all have the region's own law separates nothing the tree
// must tell apart: as a split plane it would only cut through same-law (mostly saturated)
// areas. Such facets are tried only when nothing else splits a cell.
void CellGeometry::mark_law_boundaries() {
    hyperplane::Index<int> facets(tol_.plane_key, tol_.same_plane);  // -> region
    for (std::size_t r = 0; r < p_.regions.size(); ++r)
        for (Eigen::Index i = 0; i < p_.regions[r].G.rows(); ++i)
            facets.add(p_.regions[r].G.row(i), p_.regions[r].w(i), static_cast<int>(r));
    law_boundary_.resize(p_.regions.size());
    for (std::size_t r = 0; r < p_.regions.size(); ++r)
        for (Eigen::Index i = 0; i < p_.regions[r].G.rows(); ++i) {
            bool across = false, other_law = false;
            facets.on(p_.regions[r].G.row(i), p_.regions[r].w(i), [&](int q, bool same_side) {
                if (same_side) return;
                across = true;
                other_law |= law_of(q) != p_.regions[r].law;
            });
            law_boundary_[r].push_back(!across || other_law);
        }
}

FirstMoveLaw CellGeometry::difference(const FirstMoveLaw& l, int r) const {
    const FirstMoveLaw& o = law(law_of(r));
    return {l.K0 - o.K0, l.k0 - o.k0, Eigen::VectorXd()};
}

lp::Result CellGeometry::maximize_in_cell(int r, const Path& path, const Eigen::VectorXd& c,
                                          const Eigen::VectorXd& origin, bool trust_empty) const {
    Eigen::MatrixXd G;
    Eigen::VectorXd w;
    in_cell(region(r), path, std::nullopt, G, w);
    w -= G * origin;
    const lp::Bounds b{bounds_.lo - origin, bounds_.hi - origin};
    return trust_empty ? lp::maximize_or_empty(G, w, poly::all_rows(G.rows()), c, b)
                       : lp::maximize(G, w, poly::all_rows(G.rows()), c, b);
}

double CellGeometry::thickness(int r, const Path& path, const std::optional<Hyperplane>& h,
                               Eigen::VectorXd& centre) const {
    Eigen::MatrixXd G;
    Eigen::VectorXd w;
    in_cell(region(r), path, h, G, w);
    return poly::chebyshev(G, w, bounds_, centre, std::nullopt);  // validated: keep_radius is above its accuracy
}

}  // namespace empcc::tree_steps
