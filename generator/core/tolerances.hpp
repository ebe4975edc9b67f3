// The tolerance policy: every tolerance of the pipeline, defined once, with the reason for its
// value. Geometric values are in theta units on unit-norm rows; controller values are relative
// to u_scale = max(|u_min|, |u_max|). The static members are accuracies of the numerical
// building blocks (fixed by what those blocks can certify); the others are choices, passed in
// through the stages' options, and written into partition files and generated headers
// (describe()), so a result states the policy it was built with. docs/design.md explains them.
#pragma once
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace empcc {

struct Tolerances {
    // ---- accuracies of the building blocks (not choices) ----
    // An LP answer in double is accepted when its duality gap, with the dual residual bounded
    // over a box around the parameter box, is below this relative to 1 + |value|: GLPK's
    // answers certify to ~1e-12 on the crane's regions, 1e-9 leaves room for ill-conditioned
    // ones; anything else goes to the 50-digit vertex check or the exact LP.
    static constexpr double lp_accuracy = 1e-9;
    // LP values within this many lp_accuracy of a decision threshold are settled exactly.
    static constexpr double lp_close_call = 10 * lp_accuracy;
    // A row sticking out of a polytope by less than this is redundant (facets only); a row
    // with no normal (0 <= w) violated by more than this empties its region.
    static constexpr double redundant_row = 1e-12;
    // A KKT row whose normal is shorter than this relative to 1 + |w| has none (its 50-digit
    // entries cancel to rounding noise) unless its rounding is known to be below `resolved`.
    static constexpr double zero_normal = 1e-14;
    // Rounding of a KKT row relative to its terms' magnitudes: the 50-digit law's, times the
    // condition numbers of H and S_W (u = 1e-50, with room), and the double-double
    // accumulation's per term (2^-104 per operation, with room).
    static constexpr double precise_rounding = 1e-48;
    static constexpr double dd_rounding = 1e-30;
    // A short row within this factor of its double-double rounding is taken as zero (not
    // formed again in 50 digits): its slack varies by < 1e-26 of its terms over the box.
    static constexpr double dd_noise = 1e3;
    // A short KKT row is a row when its rounding is below this relative to its normal's length:
    // then its unit row is as accurate as the others (~1e-13..1e-12; see probe_inside).
    static constexpr double resolved = 1e-12;
    // KKT of an active set in 50 digits: rows count as dependent below this Cholesky pivot
    // ratio. The crane's slabs have S_W condition numbers of 1e10 and more; 1e-8 rejected
    // real slabs 5e-9 thick, 1e-20 is far below anything a real slab reaches in 50 digits.
    static constexpr double kkt_min_pivot = 1e-20;
    // The exact reference QP checks its rounded solution's KKT residual against this (the
    // exact solution rounded once satisfies KKT to ~1e-15).
    static constexpr double reference_kkt = 1e-9;
    // A matrix of a problem file is symmetric when |H - H'| <= this * max |H_ij|.
    static constexpr double symmetry = 1e-12;
    // The most a stored plane of float or q31 tables (their planes plus residues) may be off
    // the generator's over the box, in a theta - b: a tenth of the LPs' accuracy, a hundredth
    // of the tree's margin. Beyond it generate refuses (planes far outside the box?). Not in
    // tolerance_entries: a property of the emitted tables, not of the partition or the tree.
    static constexpr double stored_plane = 1e-10;
    // A problem file's H is solvable when its condition number is at most this: beyond, the
    // double laws lose the accuracy (~1e-13 .. 1e-10) the tolerances below assume.
    static constexpr double max_condition = 1e12;
    // Steps across a facet's centre for the explorer's QP solve (theta units): 1e-6 reaches
    // the neighbour of most facets; each smaller one looks again for a region thinner than
    // the one before, down to the accuracy of the double-precision rows (~1e-10).
    static constexpr double facet_steps[] = {1e-6, 1e-8, 1e-9, 1e-10};
    // The exact QP across a facet starts from the rows whose slack at the fast QP's optimiser
    // is within this of 1 + |rhs| (a hint only: the others are checked exactly).
    static constexpr double near_slack = 1e-4;
    // Steps of the certificate's hole probes across a hole's centre (theta units): its
    // resolution (cover) first, then the rows' accuracy for regions thinner than that.
    static constexpr double hole_probe_steps[] = {1e-8, 1e-10};
    // The sampled check's fast path accepts a law that agrees with the fast QP to this
    // fraction of its tolerance (they agree to ~1e-12 almost everywhere; else the exact QP).
    static constexpr double fast_agreement = 1e-3;

    // ---- engine: critical regions and their certificate ----
    // A region is full-dimensional when its Chebyshev radius exceeds this: slivers of radius
    // 1e-8..3e-11 are real on the crane QP and the double laws are accurate to ~1e-13.
    double min_radius = 1e-12;
    // Unit normals and offsets closer than this are one hyperplane: twin facets of
    // neighbours, each computed from its own active set, agree to ~1e-13 .. 1e-10.
    double same_plane = 1e-9;
    // A vertex lies on (or inside) a row within this: the accuracy of the validated LPs.
    double vertex = 1e-9;
    // Grid of the hyperplane hash that pairs facets (far above same_plane, so twins share a
    // cell unless rounding splits them, which the lookup handles by neighbouring cells).
    double plane_key = 1e-7;
    // A row is constant on a hyperplane h when its normal's part within h is shorter than
    // this (the normal is parallel to h's): the certificate drops it there, or finds the
    // piece empty, instead of rescaling rounding noise to a unit row (twin facets carry such
    // rows: the far side of a slab 1e-10 thick).
    double parallel = 1e-7;
    // Vertex enumeration tries at most this many row subsets (C(34, 4)); beyond, LPs decide.
    std::size_t max_vertex_subsets = 50000;
    // Resolution of the coverage certificate: pieces of a facet with in-facet inradius below
    // this are not resolved (the stated size of a hole it can miss; +- the LPs' 1e-9).
    double cover = 1e-8;
    // Same-side facets whose regions overlap less thickly than this do not count as overlaps.
    double thin_overlap = 1e-10;
    // Overlapping regions are one law described twice (LICQ failure) when their optimisers
    // agree over their common part to this, relative to 1 + |U|.
    double same_optimiser = 1e-8;
    // A law matches the exact optimiser within this relative to max(1, |b|) (sampled check,
    // hole probes): 1e4 above the laws' rounding, far below any real difference of laws.
    double law_match = 1e-6;
    // Grid of the law hash that groups regions before duplicates are dropped (regions of one
    // law agree to ~1e-13, far inside a cell; only regions of one cell are compared).
    double law_key = 1e-6;
    // After the last step across a facet, the exact QP's point there counts as inside the
    // region of its optimal active set within this: the rounding of the region's 50-digit
    // rows, far below that step (1e-10).
    double probe_inside = 1e-12;

    // ---- lookup: first-move laws, merging, tree ----
    // Laws closer than this relative to their largest entry are one law (50-digit KKT laws
    // rounded to double agree to ~1e-13; the controller could not tell 1e-9 apart).
    double law_identity = 1e-9;
    // Merging accepts an envelope inside the union within this: neighbours' shared facets
    // agree only to ~1e-10, so an exact test would refuse every merge.
    double merge = 1e-9;
    // Before the envelope LPs, a pair is refused when its vertex midpoints lie this far
    // outside both regions (only refuses; the LPs decide every merge).
    double merge_refusal = 1e-6;
    // A region stays in a tree cell when its part there has an inscribed ball above this
    // (ten times the LPs' radius accuracy, so touching regions are not kept on both sides).
    double keep_radius = 1e-8;
    // The cap of a member's ball cut off by a plane stands in for an LP only for balls above
    // this radius (the validated LPs' accuracy is 1e-9).
    double cap_min_radius = 1e-7;
    // Tree planes closer than this (normal and offset) are stored once.
    double plane_share = 1e-10;

    // ---- the controller, relative to u_scale ----
    // Laws agreeing within this over a cell's parts serve it with one of them: below the
    // float rounding of u0 and 100 times below verify's double tolerance.
    double agree = 1e-8;
    // A leaf's law must serve the thin parts of its cell within this: a tenth of verify's
    // tolerance, so what the tree leaves is invisible to verify.
    double thin_float = 1e-4, thin_double = 1e-7;
    // empcc verify's default: float tables round theta and the laws to ~1e-7 relative, which
    // sliver gains (|K0| ~ 1e6) turn into ~1e-4 u_max; double tables are exact to ~1e-12.
    double verify_float = 1e-3, verify_double = 1e-6;

    double thin(bool real_double) const { return real_double ? thin_double : thin_float; }
    double verify(bool real_double) const { return real_double ? verify_double : verify_float; }
};

// The scale the controller's tolerances are relative to: max(|u_min|, |u_max|), the largest
// force u0 can take.
double u_scale(double u_min, double u_max);

// Every value by name, the choices first, then the fixed accuracies: the one list that
// partition files store and generated headers print.
std::vector<std::pair<std::string, double>> tolerance_entries(const Tolerances& tol);

// Sets the choice `name` (false if there is none of that name, or it is a fixed accuracy).
bool set_tolerance(Tolerances& tol, const std::string& name, double value);

// The engine's choices (those a partition depends on) are the same in a and b.
bool same_engine_tolerances(const Tolerances& a, const Tolerances& b);

// One line per entry, "<line_prefix>name = value" (shortest exact form), joined by newlines.
std::string describe(const Tolerances& tol, const std::string& line_prefix);

}  // namespace empcc
