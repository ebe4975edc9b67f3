// Internal to the emit layer: the tables' layout and the helpers its files share (emit.cpp the
// top level and the files, flat_tree.cpp the tree's flattening, real_tables.cpp the float and
// double tables, q31_tables.cpp the fixed-point ones, header_doc.cpp the header's document).
#pragma once
#include "emit/emit.hpp"
#include "core/tolerances.hpp"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace empcc::emit_detail {

using Values = std::map<std::string, std::string>;

// The most a stored plane (float plus residues, or q31 with its residues) may be off the
// generator's over the box (the tolerance policy's).
constexpr double max_plane_error = Tolerances::stored_plane;

// Rows of `per_line` entries, indented, comma-separated.
template <class Format>
std::string write_array(std::size_t n, std::size_t per_line, const Format& entry) {
    std::string out;
    for (std::size_t i = 0; i < n; ++i) {
        if (i % per_line == 0)
            out += i ? ",\n    " : "    ";
        else
            out += ", ";
        out += entry(i);
    }
    return out;
}

// The tree as the runtime stores it (empcc_pwa.h, EMPCC_NODE_*): the nodes in pre-order, each
// two entries (plane << 2 | kind, one child's code or both leaves' laws packed) or three (both
// leaves' codes, when the laws do not fit half an index).
struct FlatTree {
    std::vector<std::uint64_t> entries;
    std::uint64_t root = 0;
};

// What the tables hold: the planes, the laws and either the tree over them or the lattice's
// terms (law indices into laws).
struct Stored {
    const std::vector<Hyperplane>& planes;  // the tree's, or the feasible set's facets
    const std::vector<FirstMoveLaw>& laws;
    const PointLocationTree* tree = nullptr;
    const std::vector<std::vector<int>>* terms = nullptr;  // lattice
};

// Sizes of the emitted tables. C has no empty arrays: a tree that is one leaf keeps one unused
// plane, a partition without laws one unused law.
struct Layout {
    Real real = Real::Float;
    bool dbl = false;  // real == Real::Double
    bool q31 = false;  // real == Real::Q31
    bool wide = false;  // 32-bit indices
    bool lattice = false;  // terms instead of a tree (flat: the offsets, then the law indices)
    std::size_t d = 0, n_nodes = 0, n_laws = 0, n_planes = 0, n_terms = 0, n_entries = 0;
    std::size_t depth = 0;  // the tree's
    FlatTree flat;
    FixedFormat fixed;  // q31
    std::size_t plane_rows() const { return std::max<std::size_t>(n_planes, 1); }
    // the runtime reads a node's entries without bounds checks: 2 more after the last node
    std::size_t tree_rows() const { return flat.entries.size() + (lattice ? 0 : 2); }
    std::size_t law_rows() const { return std::max<std::size_t>(n_laws, 1); }
    std::size_t plane_len() const { return q31 ? d : d + 1; }  // a, b (q31: b apart, in 64 bits)
    std::size_t law_len() const { return q31 ? 2 * d + 2 : 2 * d + 1; }  // K0, u_c, c (q31: K, c, y_c, shift)
};

// The flat tree with indices of `bits` bits; empty if they cannot hold it (flat_tree.cpp).
std::optional<FlatTree> flatten(const PointLocationTree& tree, std::size_t n_laws, unsigned bits);
// The lattice's terms as the runtime stores them (empcc_pwa.h, struct empcc_pwa's terms): the
// offsets, then the law indices; empty if `bits` bits cannot hold them (flat_tree.cpp).
std::optional<FlatTree> flatten(const std::vector<std::vector<int>>& terms, std::size_t n_laws, unsigned bits);
// The tree's or the lattice's table and the struct's fields for it (flat_tree.cpp).
void node_tables(Values& v, const Layout& L);

// float and double tables (real_tables.cpp): the planes (and float residues), the laws.
void real_plane_tables(Values& v, const std::vector<Hyperplane>& planes, const ControllerInfo& info, const Layout& L);
void real_law_tables(Values& v, const std::vector<FirstMoveLaw>& laws, const Layout& L);

// q31 tables (q31_tables.cpp). scaled: v 2^frac rounded (mode -1: down, 0: to nearest, half
// up, +1: up) as an integer; NumericalError naming what when it does not fit `bits` signed bits.
long long scaled(double v, int frac, int mode, int bits, const std::string& what);
std::pair<std::vector<long long>, std::vector<long long>> fixed_box(const ParamBox& box, const FixedFormat& f);
double fixed_plane_tables(Values& v, const std::vector<Hyperplane>& planes, const ControllerInfo& info, const Layout& L);
double fixed_law_tables(Values& v, const std::vector<FirstMoveLaw>& laws, const ControllerInfo& info, const Layout& L);

// The stored planes are not as exact as the point location needs over this box (emit.cpp).
[[noreturn]] void box_too_large(const ControllerInfo& info, Real real, double error);

// The header's document (header_doc.cpp). paragraph: the caller's paragraph p rendered with the
// header's values so far.
std::string paragraph(const DocParagraph& p, const Values& header);
Values header_values(const ControllerInfo& info, const EmitOptions& opt, const Layout& L);
void reference_values(Values& v, const ControllerInfo& info, const Layout& L);
void stack_values(Values& v, const Layout& L);
void flash_values(Values& v, const Layout& L, const TableBytes& b);
void exactness_values(Values& v, const Layout& L, const FixedAccuracy& acc, const ControllerInfo& info);

}  // namespace empcc::emit_detail
