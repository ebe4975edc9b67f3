// The tree as the runtime stores it (FlatTree) and its table.
#include "emit/emit_internal.hpp"

#include "core/error.hpp"
#include "emit/render.hpp"
#include "empcc_pwa.h"  // runtime_c/: the node kinds only (no EMPCC_REAL here)

#include <stdexcept>

namespace empcc::emit_detail {

std::optional<FlatTree> flatten(const PointLocationTree& tree, std::size_t n_laws, unsigned bits) {
    const std::uint64_t max = (1ull << bits) - 1, half = bits / 2;
    const bool pack = n_laws < (1ull << half);  // law indices 0..n_laws (no region) in half
    if ((static_cast<std::uint64_t>(tree.planes.size()) << 2 | 3) > max) return std::nullopt;
    const std::size_t n = tree.nodes.size();
    std::vector<std::uint64_t> offset(n + 1, 0);
    for (std::size_t k = 0; k < n; ++k) {
        const TreeNode& t = tree.nodes[k];
        const bool leaves = t.child[0] < 0 && t.child[1] < 0;
        offset[k + 1] = offset[k] + (leaves && !pack ? 3 : 2);
        // pre-order: a node child, the first if both are, is the next node
        const int next = t.child[0] >= 0 ? t.child[0] : t.child[1];
        if (!leaves && next != static_cast<int>(k) + 1)
            throw std::logic_error("emit: the tree's nodes are not in pre-order");
    }
    const std::uint64_t n_tree = offset[n];
    if (n_tree + n_laws > max) return std::nullopt;
    const auto code = [&](int child) {
        return child >= 0 ? offset[static_cast<std::size_t>(child)]
                          : n_tree + static_cast<std::uint64_t>(PointLocationTree::leaf_of(child));
    };
    FlatTree f;
    f.root = code(tree.root);
    for (std::size_t k = 0; k < n; ++k) {
        const TreeNode& t = tree.nodes[k];
        const std::uint64_t plane = static_cast<std::uint64_t>(t.plane) << 2;
        if (t.child[0] >= 0) {
            f.entries.insert(f.entries.end(), {plane | EMPCC_NODE_NEXT_BELOW, code(t.child[1])});
        } else if (t.child[1] >= 0) {
            f.entries.insert(f.entries.end(), {plane | EMPCC_NODE_NEXT_ABOVE, code(t.child[0])});
        } else if (pack) {
            const auto law = [&](int c) { return static_cast<std::uint64_t>(PointLocationTree::leaf_of(c)); };
            f.entries.insert(f.entries.end(), {plane | EMPCC_NODE_LEAVES, law(t.child[0]) | law(t.child[1]) << half});
        } else {
            f.entries.insert(f.entries.end(), {plane | EMPCC_NODE_LEAVES_WIDE, code(t.child[0]), code(t.child[1])});
        }
    }
    return f;
}

std::optional<FlatTree> flatten(const std::vector<std::vector<int>>& terms, std::size_t n_laws, unsigned bits) {
    const std::uint64_t max = (1ull << bits) - 1;
    FlatTree f;
    std::uint64_t at = 0;
    for (const std::vector<int>& t : terms) {
        f.entries.push_back(at);
        at += t.size();
    }
    f.entries.push_back(at);
    if (at > max || n_laws > max || terms.size() + 1 + at > max) return std::nullopt;
    for (const std::vector<int>& t : terms)
        for (const int l : t) {
            if (l < 0 || static_cast<std::size_t>(l) >= n_laws) throw std::logic_error("emit: a term's law is not stored");
            f.entries.push_back(static_cast<std::uint64_t>(l));
        }
    return f;
}

// The tree, flattened (FlatTree), or the lattice's terms; the struct's fields for them.
void node_tables(Values& v, const Layout& L) {
    const std::string& p = v.at("PREFIX");
    v["TREE_LEN"] = std::to_string(L.tree_rows());
    v["TREE_DATA"] = write_array(L.tree_rows(), 16, [&](std::size_t k) {
        return std::to_string(k < L.flat.entries.size() ? L.flat.entries[k] : 0) + "u";
    });
    v["LOCATION_TABLE"] = render_doc(L.lattice ? "terms_table" : "tree_table", v);
    // every field named (C++20's designated initialisers, -Wextra): the other kind's empty
    const std::string tree = L.lattice ? "NULL" : p + "_tree", terms = L.lattice ? p + "_terms" : "NULL";
    const auto n = [&](std::size_t x) { return std::to_string(x); };
    v["LOCATION_FIELDS"] = "    .tree = " + tree + ",\n    .n_tree = " + (L.lattice ? "0" : v.at("TREE_ENTRIES")) +
                           ",\n    .root = " + (L.lattice ? "0" : v.at("ROOT")) + ",\n    .depth = " + n(L.depth) +
                           "u,\n    .terms = " + terms + ",\n    .n_terms = " + n(L.n_terms) +
                           ",\n    .n_entries = " + n(L.n_entries) + ",\n    .n_planes = " + n(L.lattice ? L.n_planes : 0) +
                           ",";
}

}  // namespace empcc::emit_detail
