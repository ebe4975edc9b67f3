// The first-move law as a lattice (max-min) of its distinct affine laws (generate --tables),
//
//   u0(theta) = max_k min_{j in I_k} l_j(theta),   theta in the feasible set K,
//
// an exact representation that needs no region hyperplanes and no point-location tree: the
// laws and the index sets are the tables. A continuous PWA function on a convex set has one
// (Tarela and Martinez; Ovchinnikov 2002; for explicit MPC Wen, Ma and Ydstie, Automatica
// 2009): with regions R_i of law a_i, I_i = {j : l_j >= l_{a_i} on R_i} gives term i = l_{a_i}
// on R_i and <= u0 everywhere. Which laws are >= (the "above" sets) and <= (the "below"
// sets) each law on each region is decided by LP (an interval bound on the region's bounding
// box and its Chebyshev centre first, so most pairs need none).
//
// Reduction (in the spirit of Xu, van den Boom, De Schutter and Wang, Automatica 2016, not
// their exact conditions): a term only has to be <= u0 on every other region, and a law of it
// that lies below a region's law over the whole region makes it so there; a greedy hitting
// set over the regions picks few such laws out of I_i. Regions that no single law of I_i lies
// below keep every law of I_i that is below their law somewhere (counted as fallbacks), and
// one LP in (theta, t) certifies that the term's min lies below their law there. Then
// terms are dropped by a greedy set cover: term k also serves region i when I_k is inside
// region i's above set. The result is checked, not assumed (check_lattice).
//
// The feasibility test (NO_REGION) stays apart: the lattice is defined on K only, and K's own
// facets tell K from the rest of the box.
#pragma once
#include "core/sampling.hpp"
#include "lookup/merge.hpp"
#include "lookup/tree.hpp"

#include <cstddef>
#include <functional>
#include <vector>

namespace empcc {

struct LatticeOptions {
    // An above/below decision holds within eps_rel (1 + the pair's difference bound over the
    // region's bounding box), u0 units: ten times the LP's accuracy (Tolerances::lp_accuracy
    // is relative to 1 + |value|), so laws that touch on a shared facet (difference 0 there)
    // are never refused for the LP's rounding.
    double eps_rel = 1e-8;
    bool reduce_literals = true;  // greedy hitting sets instead of the full above sets
    bool reduce_terms = true;     // greedy set cover of the regions by terms
    // Regions of Chebyshev radius <= this neither need a term nor bound the others' terms
    // (slivers, served by the continuity of the lattice as the tree serves its thin parts);
    // 0: every region counts.
    double thin_radius = 0;
    // A fallback term is certified when its LP gap (LatticeStats::worst_gap) is at most this
    // (u0 units; 0: 1e-6 of the largest |k0|, at least 1e-6).
    double cert_tol = 0;
    // A region whose above set makes no certified term is split by a law's crossing
    // hyperplane, at most this deep (the pieces approach unique-order regions).
    int max_split_depth = 40;
    // At most this many pieces per region (the splits' work grows with the pieces, 2^depth at
    // worst); past it the region's term stays uncertified.
    std::size_t max_pieces = 64;
    int threads = 1;
};

struct LatticePWA {
    int n_theta = 0;
    std::size_t n_laws = 0;
    std::vector<std::vector<int>> terms;  // law indices, each term's own law first

    // max over terms of min over its laws, laws[j].at(theta) in double, each law evaluated
    // once (no early exit).
    double eval(const std::vector<FirstMoveLaw>& laws, const Eigen::VectorXd& theta) const;
    std::size_t entries() const;
    std::size_t laws_used() const;  // distinct laws appearing in the terms
};

struct LatticeStats {
    std::size_t regions = 0;  // law-carrying regions the lattice is built over
    std::size_t pairs = 0;    // (region, law) pairs classified
    std::size_t lps = 0;      // LPs solved for them (the others settled by box bound or centre)
    std::size_t full_terms = 0, full_entries = 0;  // the unreduced lattice (one term per region)
    std::size_t hit_fallbacks = 0;  // (term, region) pairs no single law settled
    // Of those, the pairs where the LP max over the region of min over the term's laws of
    // (law - region's law) exceeded cert_tol (the term may exceed the first move there) after
    // max_split_depth splits, and the largest such max over all fallbacks (split or not).
    std::size_t uncertified = 0;
    double worst_gap = 0;
    std::size_t splits = 0;  // region splits made to certify terms
    // pieces left uncertified: no law crosses their law inside them (a unique-order piece:
    // the data, not the construction, is at fault) / max_split_depth reached
    std::size_t unsplittable = 0, split_depth_reached = 0;
    std::size_t thin_pieces = 0;  // pieces of radius <= thin_radius, left to continuity
    std::size_t terms = 0, entries = 0;
    double seconds = 0;
};

// The lattice over the law-carrying regions of partition (merged or not); regions without a
// law (outside K) are ignored. NumericalError if an LP fails.
LatticePWA build_lattice(const FirstMovePartition& partition, const LatticeOptions& options = {},
                         LatticeStats* stats = nullptr);

struct LatticeCheck {
    std::size_t points = 0;  // centres, facet centres and the extra samples, all inside law regions
    std::size_t failures = 0;  // |lattice - region law| > tol, regions thicker than thin_radius
    double max_error = 0;  // u0 units, those regions
    int worst_region = -1;
    Eigen::VectorXd worst_theta;
    // Points of regions of Chebyshev radius <= thin_radius (slivers far below what a float
    // theta resolves), counted apart: the merged partition overlaps there (such a sliver can
    // lie 1e-5 deep inside a thicker region of another law), so its law is not the first
    // move at every point of it; the caller judges these points against the exact QP.
    std::size_t thin_points = 0, thin_failures = 0;
    double thin_max_error = 0;
    std::vector<std::pair<Eigen::VectorXd, int>> thin_failed;  // (theta, region), the first 100
};

// The lattice against each law region's law at its Chebyshev centre and at the centre of each
// of its facets (where the neighbours' laws meet it), and at `samples` random points of the
// box that fall in some law region (the thickest one holding it; seed fixed).
LatticeCheck check_lattice(const LatticePWA& lattice, const FirstMovePartition& partition, double tol,
                           std::size_t samples = 0, std::uint64_t seed = seeds::lattice_check, double thin_radius = 0);
// The same check of any evaluator of u0 (unclamped) on the feasible set.
LatticeCheck check_pwa(const std::function<double(const Eigen::VectorXd&)>& u0, const FirstMovePartition& partition,
                       double tol, std::size_t samples = 0, std::uint64_t seed = seeds::lattice_check,
                       double thin_radius = 0);

// Flash a C runtime would need, float tables (4-byte reals), 16-bit indices where they fit:
//   laws        n_laws x (2d + 1) reals: K0, the law's centre, u0 at the centre (as the tree's)
//   index       entries x uint16: the terms' law indices, concatenated
//   offsets     (terms + 1) x uint16: where each term starts
//   feasibility rows of K x (d + 1) reals (a theta <= b), the NO_REGION test
//   box         2d reals
struct LatticeBytes {
    std::size_t laws = 0, index = 0, offsets = 0, feasibility = 0, box = 0;
    std::size_t total() const { return laws + index + offsets + feasibility + box; }
};
LatticeBytes lattice_bytes(const LatticePWA& lattice, std::size_t feasibility_rows, std::size_t real_bytes = 4);

// Worst-case work of one evaluation as the runtime does it (runtime_c/empcc_pwa.h): plane tests
// (d multiply-adds and a comparison each), law evaluations (d multiply-adds) and comparisons of
// law values (the lattice's min and max). One operation: a multiply-add or a comparison.
struct WorstCase {
    std::size_t plane_tests = 0, laws = 0, comparisons = 0, d = 0;
    std::size_t operations() const { return (plane_tests + laws) * d + plane_tests + comparisons; }
};
// The tree: depth plane tests, then one law.
WorstCase tree_worst_case(std::size_t depth, std::size_t d);
// The lattice, the same at every theta of the feasible set: every facet tested, every law
// evaluated once, entries - terms comparisons for the terms' minima, terms - 1 for the max.
WorstCase lattice_worst_case(std::size_t facets, std::size_t laws, std::size_t terms, std::size_t entries,
                             std::size_t d);

// Operations of the LOTBST prototype's cost model: affine evaluations and comparisons.
struct OpCount {
    std::size_t affine = 0, comparisons = 0;
};
OpCount lattice_ops(const LatticePWA& lattice);

// LOTBST (Bayat, Johansen and Jalali, IEEE TCST 2011): an orthogonal (axis-aligned) search
// tree, truncated where a cell's local lattice is cheap enough, with a lattice in each leaf
// over the laws of the regions that reach into the leaf's cell (K n cell is convex, so the
// lattice theorem holds there). The tree trades flash for time with an exact result.
struct LotbstOptions {
    std::size_t max_leaf_ops = 200;  // a leaf's lattice: affine evaluations + comparisons
    int max_depth = 14;
    LatticeOptions lattice;  // per leaf (its thin_radius also drops the clipped slivers)
};

struct LotbstNode {
    int axis = 0;
    double threshold = 0;  // theta[axis] <= threshold: child[0]
    int child[2] = {0, 0};  // >= 0 a node, < 0 a leaf: -1 - leaf index
};

struct LotbstLeaf {
    Eigen::VectorXd lo, hi;  // the cell
    std::vector<int> laws;  // the local laws (global indices); the lattice's terms index them
    LatticePWA lattice;  // terms in GLOBAL law indices (for eval); lattice.n_laws = laws.size()
    std::size_t entries = 0;
};

struct Lotbst {
    std::vector<LotbstNode> nodes;
    std::vector<LotbstLeaf> leaves;
    int root = -1;  // a node, or -1 - leaf
    int depth = 0;  // most axis tests on a path
    double eval(const std::vector<FirstMoveLaw>& laws, const Eigen::VectorXd& theta) const;
};

struct LotbstStats {
    std::size_t nodes = 0, leaves = 0, empty_leaves = 0, lps = 0, uncertified = 0, hit_fallbacks = 0;
    std::size_t law_refs = 0, terms = 0, entries = 0;  // summed over leaves
    std::size_t max_leaf_affine = 0, max_leaf_comparisons = 0, max_leaf_ops = 0;
    std::size_t over_budget_leaves = 0;  // leaves at max_depth still above max_leaf_ops
    double worst_gap = 0;  // LatticeStats::worst_gap over the leaves
    int depth = 0;
    double seconds = 0;
};

Lotbst build_lotbst(const FirstMovePartition& partition, const LotbstOptions& options = {},
                    LotbstStats* stats = nullptr);

// Float tables: the global laws as in lattice_bytes; nodes 4-byte threshold + 1-byte axis +
// 2 x int16 child = 9 B; leaves 8 B (offsets and counts, uint16); each leaf's local law map
// (uint16 global indices), its term offsets (uint8 where a leaf has < 256 entries, else
// uint16) and entries (uint8 local indices where < 256 local laws, else uint16); K's rows
// and the box.
struct LotbstBytes {
    std::size_t laws = 0, nodes = 0, leaves = 0, law_maps = 0, offsets = 0, index = 0, feasibility = 0, box = 0;
    std::size_t total() const { return laws + nodes + leaves + law_maps + offsets + index + feasibility + box; }
};
LotbstBytes lotbst_bytes(const Lotbst& t, std::size_t n_laws, int n_theta, std::size_t feasibility_rows);

// Worst case: depth comparisons, then the costliest leaf, after K's rows.
OpCount lotbst_worst_ops(const Lotbst& t, std::size_t feasibility_rows);

}  // namespace empcc
