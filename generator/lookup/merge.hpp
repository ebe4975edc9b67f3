// The first-move view of a partition, and the merging of regions that share a first-move law.
// The controller applies only u0 = K0 theta + k0, so regions with equal (K0, k0) need not be
// told apart; adjacent ones whose union is convex become one polytope (envelope test of
// Bemporad, Fukuda and Torrisi 2001: P u Q is convex iff env(P, Q) = P u Q).
#pragma once
#include "core/tolerances.hpp"
#include "engine/sampled_check.hpp"
#include "engine/mpqp.hpp"
#include "numerics/lp.hpp"

#include <vector>

namespace empcc {

// u0 = K0 theta + k0, and a point of the law's largest region: the controller evaluates it
// as K0 (theta - center) + u0(center), because slivers have |K0| ~ 1e5..1e6 with k0 ~ -1e5,
// whose terms cancel to ~100 N (in float, to +-0.03 N, around the origin).
struct FirstMoveLaw {
    Eigen::RowVectorXd K0;
    double k0 = 0;
    Eigen::VectorXd center;
    double at(const Eigen::VectorXd& theta) const { return K0.dot(theta) + k0; }
};

// A convex polytope G theta <= w (unit rows, facets only) on which law `law` holds; law ==
// laws.size() (FirstMovePartition::no_law()) marks a piece of the box where the QP is
// infeasible.
struct LawRegion {
    Eigen::MatrixXd G;
    Eigen::VectorXd w;
    Eigen::VectorXd center;  // Chebyshev centre and radius
    double radius = 0;
    int law = 0;
};

struct FirstMovePartition {
    ParamBox box;
    std::vector<FirstMoveLaw> laws;  // distinct, in order of first appearance over the regions
    std::vector<LawRegion> regions;
    // Laws closer than this in every entry of (K0, k0) are one law: Tolerances::law_identity of
    // the largest entry (for the crane |k0| <= u_max).
    double law_tol = 0;
    int no_law() const { return static_cast<int>(laws.size()); }
};

// (K0, k0) on a grid of tol: equal keys, one law.
std::vector<long long> law_key(const Eigen::RowVectorXd& K0, double k0, double tol);

// The partition's regions with their first-move laws identified (no merging), plus the part
// of the box where the QP is infeasible (outside the feasible set K of feasible_set_facets)
// as pieces without a law: box n {g_j theta >= w_j} n {g_i theta <= w_i, i < j}, so that the
// tree tells "no feasible MPC problem" apart instead of extending a neighbour's law there.
// Uses tol.law_identity, tol.min_radius and tol.merge (the box clipping's slack); K's exact
// LPs on `threads` threads.
FirstMovePartition first_move_partition(const Partition& partition, const MpQP& qp, const Tolerances& tol = {},
                                        int threads = 2);

// r n box, facets only, centre and radius recomputed; false if nothing of r with an interior
// (Chebyshev radius above tol.min_radius) lies in the box. LPs within `bounds` (poly::lp_bounds
// of the parameter box).
bool clip_to_box(LawRegion& r, const ParamBox& box, const lp::Bounds& bounds, const Tolerances& tol);

struct MergeOptions {
    int threads = 2;
    // tol.merge: a row counts as valid over a region, and the envelope as inside the union,
    // within it (a merged region may exceed the union by that much; u0 is continuous in theta,
    // so the error there is below |K0| tol.merge). tol.merge_refusal, tol.vertex and
    // tol.max_vertex_subsets: the quick refusal; tol.plane_key and tol.same_plane: the facet
    // index pairing neighbours; tol.min_radius: the envelope's thickness test.
    Tolerances tol;
    // Refuse pairs whose vertex midpoints lie clearly outside both before the envelope's LPs
    // (same merges, much faster); false only to check that claim.
    bool quick_refusal = true;
};

struct MergeStats {
    std::size_t before = 0, after = 0;
    std::size_t pairs_tested = 0, merges = 0;
    double seconds = 0;
};

// Greedy merging within each law: a region absorbs a neighbour (regions with facets on one
// hyperplane, facing each other) whenever their envelope lies in their union; repeated until
// no neighbour merges. Deterministic: regions and neighbours are visited in index order, laws
// are independent (one thread each at a time).
FirstMovePartition merge_regions(const FirstMovePartition& in, const MergeOptions& options = {},
                                 MergeStats* stats = nullptr);

}  // namespace empcc
