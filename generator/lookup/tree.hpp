// Point location for the first-move law: a binary search tree over hyperplanes (Tondel,
// Johansen and Bemporad 2003). Each node tests a theta <= b; a leaf names a first-move law,
// or that no region lies there (outside the feasible set). The tree only has to tell laws
// apart, not regions: a cell whose regions all share one law is a leaf, whatever their number.
#pragma once
#include "core/tolerances.hpp"
#include "lookup/merge.hpp"

#include <limits>
#include <vector>

namespace empcc {

struct Hyperplane {
    Eigen::RowVectorXd a;  // unit normal
    double b = 0;
};

struct TreeNode {
    int plane = 0;  // index into PointLocationTree::planes
    int child[2] = {0, 0};  // [0]: a theta <= b, [1]: a theta > b; >= 0 a node, < 0 a leaf code
};

struct PointLocationTree {
    std::vector<Hyperplane> planes;  // shared between nodes
    std::vector<TreeNode> nodes;  // nodes[0] is the root (if root >= 0)
    int root = 0;  // a node index, or a leaf code if the tree is a single leaf
    int laws = 0;  // leaf codes: law index, or `laws` for "no region"
    int depth = 0;  // most plane tests on any path
    std::size_t forced_leaves = 0;  // cells whose regions no plane separated (see TreeStats)
    std::size_t agreed_leaves = 0;  // cells whose laws agree within agree_tol (see TreeOptions)
    double agree_gap = 0;  // the largest difference certified in those cells
    std::size_t thin_splits = 0;  // thin parts split out (see TreeOptions::thin_tol)

    static int leaf_code(int leaf) { return -1 - leaf; }
    static int leaf_of(int code) { return -1 - code; }
    // Law index at theta (-1: no region), and the number of plane tests taken in *tests.
    int locate(const Eigen::VectorXd& theta, int* tests = nullptr) const;
};

struct TreeOptions {
    // tol.keep_radius: a region stays in a child cell when its part there is thicker (thinner
    // parts are served by another law of the cell, mostly a neighbour's: the MPC law is
    // continuous; see thin_tol for when not). tol.cap_min_radius: the ball-cap shortcut for
    // the straddlers' LPs. tol.plane_share: tree planes stored once. tol.plane_key and
    // tol.same_plane: the facet index that finds law boundaries. tol.vertex, tol.max_vertex_subsets: hull points, and a
    // region within tol.vertex of a plane lies on one side.
    Tolerances tol;
    // A thin part is not always served by a neighbour's law: in sliver clusters (gains up to
    // 1e7 per theta unit) a saturated law from a region micrometres away may serve it far
    // off. So the thin parts are carried down the tree, and a leaf whose law, clamped, differs
    // from a thin part's by more than this (u0 units) over it (hull points, then LPs) is split
    // further with that part as a member (0: thin parts are not checked).
    double thin_tol = 0;
    int candidate_regions = 24;  // regions whose facets are tried as split planes at each node
    // Planes are ranked by max(laws left, laws right) + split_weight (laws left + laws right),
    // first with regions counted by their hull points, then exactly (after the LP assignment)
    // for the best exact_candidates. Ranking several exactly gives shallower and smaller
    // trees; the weight of the total trades a little depth for fewer nodes.
    int exact_candidates = 4;
    double split_weight = 0.2;
    // A cell whose regions' laws all agree within this (u0 units) with one of them, over
    // their parts in the cell, is a leaf of that law: the overlapping regions that describe
    // one optimiser under several bases of a degenerate active set (0: off).
    double agree_tol = 0;
    int threads = 2;  // the tree is the same for any number
    // The clamp the runtime applies to u0: a cell of saturated regions and one unsaturated law
    // is a leaf of that law when it reaches the bound over them (infinite: no clamp).
    double u_min = -std::numeric_limits<double>::infinity();
    double u_max = std::numeric_limits<double>::infinity();
};

struct TreeStats {
    std::size_t nodes = 0, leaves = 0, planes = 0, empty_leaves = 0;
    // Leaves where the regions of different laws left in the cell could not be split (their
    // parts outside each other thinner than tol.keep_radius): served by the thickest one.
    std::size_t forced_leaves = 0;
    std::size_t agreed_leaves = 0;  // see TreeOptions::agree_tol
    double agree_gap = 0;  // the largest law difference certified in them
    std::size_t thin_splits = 0;  // see TreeOptions::thin_tol
    int depth = 0;
    double mean_depth = 0;  // over the box volume (uniform samples)
    double seconds = 0;
};

// The tree over a first-move partition (merged or not). Split planes are region facets,
// chosen to minimise the larger child (regions counted by their hull points); regions
// that straddle the chosen plane are assigned by LP. Deterministic.
PointLocationTree build_tree(const FirstMovePartition& partition, const TreeOptions& options = {},
                             TreeStats* stats = nullptr);

}  // namespace empcc
