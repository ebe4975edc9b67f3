// The tree's construction: depth-first over cells, each a leaf (LeafRules) or split
// (SplitChooser); the cells at parallel_depth built as subtrees in parallel, then numbered
// in pre-order.
#include "lookup/tree.hpp"

#include "core/parallel.hpp"
#include "core/sampling.hpp"
#include "lookup/tree_steps.hpp"

#include <algorithm>
#include <chrono>
#include <map>

namespace empcc {

int PointLocationTree::locate(const Eigen::VectorXd& theta, int* tests) const {
    int code = root, n = 0;
    while (code >= 0) {
        const TreeNode& node = nodes[static_cast<std::size_t>(code)];
        const Hyperplane& h = planes[static_cast<std::size_t>(node.plane)];
        code = node.child[h.a.dot(theta) <= h.b ? 0 : 1];
        ++n;
    }
    if (tests) *tests = n;
    const int leaf = leaf_of(code);
    return leaf == laws ? -1 : leaf;
}

namespace {

using namespace tree_steps;

// Cells at this depth are built as independent subtrees, in parallel (see Builder::run): 2^6
// of them at most, enough to keep a few threads busy, fixed so the tree does not depend on
// the number of threads.
constexpr std::size_t parallel_depth = 6;

// A cell left for later: its path, members and thin parts.
struct Cell {
    Path path;
    Members members;
    Thin thin;
};

// A subtree under construction, numbered on its own: nodes (child codes >= 0 are its
// nodes, < 0 leaf codes, <= Builder::pending_code(0) its pending cells) and its planes.
struct Fragment {
    explicit Fragment(const Tolerances& tol) : plane_ids(tol) {}
    int root = 0;
    std::vector<TreeNode> nodes;
    std::vector<Hyperplane> planes;
    PlaneStore plane_ids;
    std::vector<Cell> pending;
    int depth = 0;
    std::size_t forced_leaves = 0, agreed_leaves = 0, thin_splits = 0;
    double agree_gap = 0;
};

// The fragment's counts added to the tree's.
void add_counts(const Fragment& f, PointLocationTree& tree) {
    tree.depth = std::max(tree.depth, f.depth);
    tree.forced_leaves += f.forced_leaves;
    tree.agreed_leaves += f.agreed_leaves;
    tree.agree_gap = std::max(tree.agree_gap, f.agree_gap);
    tree.thin_splits += f.thin_splits;
}

class Builder {
  public:
    Builder(const FirstMovePartition& p, const TreeOptions& opt)
        : opt_(opt), geometry_(p, opt), splits_(geometry_, opt), leaves_(geometry_, opt), laws_(p.no_law()) {}

    // The cells at parallel_depth are left pending by the first pass, built as subtrees of
    // their own on TreeOptions::threads threads, then everything is numbered in pre-order
    // (nodes and planes in order of first use): the tree a single depth-first pass would build.
    PointLocationTree run() {
        Fragment top(opt_.tol);
        Path path;
        top.root = build(top, path, geometry_.all_members(), {}, true);
        std::vector<Fragment> sub(top.pending.size(), Fragment(opt_.tol));
        parallel(opt_.threads, sub.size(), [&](std::size_t i) {
            Cell& cell = top.pending[i];
            sub[i].root = build(sub[i], cell.path, cell.members, cell.thin, false);
            cell = Cell();  // its members are no longer needed
        });
        PointLocationTree tree;
        tree.laws = laws_;
        PlaneStore plane_ids(opt_.tol);
        tree.root = renumber(top, sub, top, top.root, tree, plane_ids);
        add_counts(top, tree);
        for (const Fragment& f : sub) add_counts(f, tree);
        return tree;
    }

  private:
    int pending_code(std::size_t i) const { return PointLocationTree::leaf_code(laws_ + 1) - static_cast<int>(i); }

    // The child code of the cell {path} n box holding the members R and the thin parts T,
    // built into f (or left pending in f at parallel_depth if defer).
    int build(Fragment& f, Path& path, Members R, Thin T, bool defer) {
        f.depth = std::max(f.depth, static_cast<int>(path.size()));
        Leaf kind = Leaf::one_law;
        double gap = 0;
        if (const int law = leaves_.leaf_law(path, R, kind, gap); law >= 0) {
            Members promoted = leaves_.unserved(law, path, T);
            if (promoted.empty()) return leaf(f, law, kind, gap);
            // The thin parts the law does not serve become members: the cell is split until a
            // law that serves them does (T shrinks, so this ends).
            f.thin_splits += promoted.size();
            R.insert(R.end(), promoted.begin(), promoted.end());
            sort_by_region(R);
            return build(f, path, std::move(R), std::move(T), defer);
        }
        if (defer && path.size() == parallel_depth) {
            f.pending.push_back({path, std::move(R), std::move(T)});
            return pending_code(f.pending.size() - 1);
        }
        Split s;
        if (!splits_.choose(path, R, s)) {
            ++f.forced_leaves;
            return leaves_.forced_leaf(path, R);
        }
        splits_.split_thin(T, s);
        return node(f, path, s, defer);
    }

    // The leaf code of law, counted in f.
    static int leaf(Fragment& f, int law, Leaf kind, double gap) {
        if (kind == Leaf::agreeing) {
            ++f.agreed_leaves;
            f.agree_gap = std::max(f.agree_gap, gap);
        }
        return PointLocationTree::leaf_code(law);
    }

    // A node of f testing s's plane, with the children built from s's sides.
    int node(Fragment& f, Path& path, Split& s, bool defer) {
        const int node = static_cast<int>(f.nodes.size());
        f.nodes.emplace_back();
        f.nodes[static_cast<std::size_t>(node)].plane = f.plane_ids.index(f.planes, s.h);
        path.push_back(s.h);
        const int left = build(f, path, std::move(s.left), std::move(s.thin_left), defer);
        path.back() = {-s.h.a, -s.h.b};
        const int right = build(f, path, std::move(s.right), std::move(s.thin_right), defer);
        path.pop_back();
        f.nodes[static_cast<std::size_t>(node)].child[0] = left;
        f.nodes[static_cast<std::size_t>(node)].child[1] = right;
        return node;
    }

    // The code `code` of fragment f (top: the first pass, sub: its pending cells' subtrees)
    // copied into tree in pre-order.
    int renumber(const Fragment& top, const std::vector<Fragment>& sub, const Fragment& f, int code,
                 PointLocationTree& tree, PlaneStore& plane_ids) const {
        if (&f == &top && code <= pending_code(0)) {
            const Fragment& s = sub[static_cast<std::size_t>(pending_code(0) - code)];
            return renumber(top, sub, s, s.root, tree, plane_ids);
        }
        if (code < 0) return code;
        const TreeNode& n = f.nodes[static_cast<std::size_t>(code)];
        const int node = static_cast<int>(tree.nodes.size());
        tree.nodes.emplace_back();
        tree.nodes[static_cast<std::size_t>(node)].plane =
            plane_ids.index(tree.planes, f.planes[static_cast<std::size_t>(n.plane)]);
        for (int c = 0; c < 2; ++c) {
            const int child = renumber(top, sub, f, n.child[c], tree, plane_ids);
            tree.nodes[static_cast<std::size_t>(node)].child[c] = child;
        }
        return node;
    }

    const TreeOptions& opt_;
    CellGeometry geometry_;
    SplitChooser splits_;
    LeafRules leaves_;
    int laws_ = 0;
};

// Mean plane tests over the box volume (uniform samples, fixed seed).
double mean_depth(const PointLocationTree& tree, const ParamBox& box) {
    const std::size_t samples = 20000;
    long total = 0;
    for (const Eigen::VectorXd& th : random_points(box, samples, seeds::tree_depth)) {
        int tests = 0;
        tree.locate(th, &tests);
        total += tests;
    }
    return static_cast<double>(total) / samples;
}

TreeStats stats_of(const PointLocationTree& tree, const ParamBox& box) {
    TreeStats s;
    s.nodes = tree.nodes.size();
    s.planes = tree.planes.size();
    s.forced_leaves = tree.forced_leaves;
    s.agreed_leaves = tree.agreed_leaves;
    s.agree_gap = tree.agree_gap;
    s.thin_splits = tree.thin_splits;
    for (const TreeNode& n : tree.nodes)
        for (int c : n.child)
            if (c < 0) {
                ++s.leaves;
                if (PointLocationTree::leaf_of(c) == tree.laws) ++s.empty_leaves;
            }
    if (tree.root < 0) s.leaves = 1;
    s.depth = tree.depth;
    s.mean_depth = mean_depth(tree, box);
    return s;
}

}  // namespace

PointLocationTree build_tree(const FirstMovePartition& partition, const TreeOptions& options, TreeStats* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    PointLocationTree tree = Builder(partition, options).run();
    if (stats) {
        *stats = stats_of(tree, partition.box);
        stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return tree;
}

}  // namespace empcc
