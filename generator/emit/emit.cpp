#include "emit/emit.hpp"

#include "emit/embedded_files.hpp"
#include "emit/emit_internal.hpp"
#include "emit/render.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

namespace empcc {

const char* const generator_version = EMPCC_VERSION;

std::string real_literal(double v, bool dbl, const std::string& what) {
    if (!std::isfinite(v)) throw NumericalError("generate: " + what + " is " + std::to_string(v) + " (not finite)");
    char buf[40];
    if (dbl) {
        std::snprintf(buf, sizeof buf, "%.17g", v);
    } else {
        const float f = static_cast<float>(v);
        if (!std::isfinite(f))
            throw NumericalError("generate: " + what + " = " + std::to_string(v) + " overflows float");
        std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(f));
    }
    std::string s = buf;
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return dbl ? s : s + "f";
}

namespace emit_detail {

// The stored planes are not as exact as the point location needs over this box: float and q31
// tables carry some 40 bits of each plane (24 or 31 plus 16-bit residues), and a test near a
// plane must be right to max_plane_error in theta units, absolutely: large boxes do not allow it
// (the double integrator's float tables fail from about +-100). A property of the box's size,
// so the file's or the option's to change.
[[noreturn]] void box_too_large(const ControllerInfo& info, Real real, double error) {
    const double sum = info.box.lo.cwiseAbs().cwiseMax(info.box.hi.cwiseAbs()).sum();
    char what[400];
    std::snprintf(what, sizeof what,
                  ": the parameter box (%s; |theta_i| summed up to %g) is too large for --real %s tables: their planes "
                  "are exact only to %.2g over it, and the point location needs %g; use --real double, or give the "
                  "parameters units in which the box is smaller",
                  info.box_source.c_str(), sum, real_name(real), error, max_plane_error);
    throw InputError(info.input_name + what);
}

}  // namespace emit_detail

using namespace emit_detail;

Real parse_real(const std::string& name) {
    if (name == "float") return Real::Float;
    if (name == "double") return Real::Double;
    if (name == "q31") return Real::Q31;
    throw OptionError("--real = " + name + ": must be float, double or q31");
}

const char* real_name(Real r) { return r == Real::Float ? "float" : r == Real::Double ? "double" : "q31"; }

void check_prefix(const std::string& p) {
    // A letter first: identifiers with a leading underscore are the C implementation's (and a
    // loaded controller's prefix must not reach names such as __libc_start_main).
    const bool ok =
        !p.empty() && std::isalpha(static_cast<unsigned char>(p[0])) &&
        std::all_of(p.begin(), p.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
    if (!ok)
        throw OptionError("--prefix = '" + p +
                          "': must be a C identifier starting with a letter ([A-Za-z][A-Za-z0-9_]*)");
    if (p.size() > 24) throw OptionError("--prefix = '" + p + "': at most 24 characters");
}

namespace {

Layout layout_of(const Stored& s, const ControllerInfo& info, Real real) {
    Layout L;
    L.real = real;
    L.dbl = real == Real::Double;
    L.q31 = real == Real::Q31;
    L.d = static_cast<std::size_t>(info.box.lo.size());
    L.n_laws = s.laws.size();
    L.n_planes = s.planes.size();
    L.lattice = s.terms != nullptr;
    // u0's q31 format holds every u in [-u_scale, u_scale], u_safe included
    if (!(info.u_safe >= info.u_min && info.u_safe <= info.u_max))
        throw std::logic_error("emit: u_safe outside [u_min, u_max]");
    if (L.q31) L.fixed = fixed_format(info.box, u_scale(info.u_min, info.u_max));
    const auto flat = [&](unsigned bits) {
        return L.lattice ? flatten(*s.terms, L.n_laws, bits) : flatten(*s.tree, L.n_laws, bits);
    };
    if (std::optional<FlatTree> f = flat(16)) {
        L.flat = std::move(*f);
    } else if (std::optional<FlatTree> w = flat(32)) {
        L.wide = true;
        L.flat = std::move(*w);
    } else {
        throw NumericalError(std::string("generate: ") + (L.lattice ? "lattice" : "tree") +
                             " too large for 32-bit indices");
    }
    if (L.lattice) {
        L.n_terms = s.terms->size();
        L.n_entries = L.flat.entries.size() - L.n_terms - 1;
        if (L.n_terms == 0 || L.n_laws == 0) throw std::logic_error("emit: a lattice without terms");
    } else {
        L.n_nodes = s.tree->nodes.size();
        L.depth = static_cast<std::size_t>(s.tree->depth);
    }
    return L;
}

TableBytes table_bytes(const Layout& L) {
    const std::size_t r = L.dbl ? 8 : 4, ix = L.wide ? 4 : 2;
    TableBytes b;
    b.index_bytes = ix;
    b.planes =
        L.plane_rows() * L.plane_len() * (L.dbl ? r : r + 2);  // float, q31 (A as two int16): with the 16-bit residues
    if (L.q31) b.planes += L.plane_rows() * (8 + 2);  // B, 64 bits, and its residue
    b.nodes = L.tree_rows() * ix;
    b.laws = L.law_rows() * L.law_len() * r;
    b.other = 2 * L.d * r;
    return b;
}

std::vector<GeneratedFile> emit_files(const Stored& s, const ControllerInfo& info, const EmitOptions& opt,
                                      TableBytes* bytes, FixedAccuracy* accuracy) {
    check_prefix(opt.prefix);
    const Layout L = layout_of(s, info, opt.real);
    Values v = header_values(info, opt, L);
    reference_values(v, info, L);
    stack_values(v, L);
    FixedAccuracy acc;
    if (L.q31) {
        const auto [lo, hi] = fixed_box(info.box, L.fixed);
        v["BOX_LO"] = write_array(L.d, L.d, [&](std::size_t i) { return std::to_string(lo[i]); });
        v["BOX_HI"] = write_array(L.d, L.d, [&](std::size_t i) { return std::to_string(hi[i]); });
        acc.plane_error = fixed_plane_tables(v, s.planes, info, L);
        if (!(acc.plane_error <= max_plane_error)) box_too_large(info, L.real, acc.plane_error);
        acc.law_error = fixed_law_tables(v, s.laws, info, L);
    } else {
        v["BOX_LO"] = write_array(L.d, L.d, [&](std::size_t i) {
            return real_literal(info.box.lo(static_cast<Eigen::Index>(i)), L.dbl, "box_lo[" + std::to_string(i) + "]");
        });
        v["BOX_HI"] = write_array(L.d, L.d, [&](std::size_t i) {
            return real_literal(info.box.hi(static_cast<Eigen::Index>(i)), L.dbl, "box_hi[" + std::to_string(i) + "]");
        });
        real_plane_tables(v, s.planes, info, L);
        real_law_tables(v, s.laws, L);
    }
    v["BOX_LO_LIST"] = v.at("BOX_LO").substr(4);  // without write_array's indentation
    v["BOX_HI_LIST"] = v.at("BOX_HI").substr(4);
    exactness_values(v, L, acc, info);
    node_tables(v, L);
    if (accuracy) *accuracy = acc;
    TableBytes b = table_bytes(L);
    b.code = code_bytes(opt.real, L.d, opt.target, L.lattice).bytes;
    flash_values(v, L, b);
    if (bytes) *bytes = b;
    const std::string& p = opt.prefix;
    return {{p + "_mpc_config.h", render_template("templates/mpc_config.h.in", v)},
            {p + "_mpc.h", render_template("templates/mpc.h.in", v)},
            {p + "_mpc.c", render_template("templates/mpc.c.in", v)},
            {"empcc_pwa.h", embedded_file("runtime_c/empcc_pwa.h")},
            {"example_main.c", render_template("templates/example_main.c.in", v)},
            {"CMakeLists.txt", render_template("templates/CMakeLists.txt.in", v)}};
}

}  // namespace

std::vector<GeneratedFile> emit_controller(const PointLocationTree& tree, const FirstMovePartition& fm,
                                           const ControllerInfo& info, const EmitOptions& opt, TableBytes* bytes,
                                           FixedAccuracy* accuracy) {
    return emit_files(Stored{tree.planes, fm.laws, &tree, nullptr}, info, opt, bytes, accuracy);
}

std::vector<GeneratedFile> emit_lattice_controller(const LatticePWA& lattice, const std::vector<Hyperplane>& facets,
                                                   const FirstMovePartition& fm, const ControllerInfo& info,
                                                   const EmitOptions& opt, TableBytes* bytes,
                                                   FixedAccuracy* accuracy) {
    // only the laws the terms use, in the partition's order, and the terms renumbered to them
    std::vector<int> index(fm.laws.size(), -1);
    for (const std::vector<int>& t : lattice.terms)
        for (const int l : t) index.at(static_cast<std::size_t>(l)) = 0;
    std::vector<FirstMoveLaw> laws;
    for (std::size_t l = 0; l < index.size(); ++l)
        if (index[l] == 0) {
            index[l] = static_cast<int>(laws.size());
            laws.push_back(fm.laws[l]);
        }
    std::vector<std::vector<int>> terms = lattice.terms;
    for (std::vector<int>& t : terms)
        for (int& l : t) l = index[static_cast<std::size_t>(l)];
    return emit_files(Stored{facets, laws, nullptr, &terms}, info, opt, bytes, accuracy);
}

const char* const controller_manifest = "empcc_manifest.txt";

void write_controller(const std::string& dir, const std::vector<GeneratedFile>& files) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::remove(fs::path(dir) / controller_manifest, ec);
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec))
        if (is_temporary_name(e.path().filename().string())) fs::remove(e.path(), ec);
    write_files(dir, files);
    std::string manifest;
    for (const GeneratedFile& f : files) manifest += text_hash(f.text) + "  " + f.name + "\n";
    write_files(dir, {{controller_manifest, manifest}});
}

std::size_t min_table_bytes(std::size_t laws, std::size_t d, Real real, bool lattice) {
    Layout L;
    L.d = d;
    L.n_laws = laws;
    L.q31 = real == Real::Q31;
    const std::size_t r = real == Real::Double ? 8 : 4;
    // a tree: at least laws - 1 nodes of two 16-bit entries; a lattice: every law in a term, and
    // a term's two offsets
    const std::size_t location = lattice ? (laws + 2) * sizeof(std::uint16_t)
                                         : (laws > 0 ? laws - 1 : 0) * 2 * sizeof(std::uint16_t);
    return L.law_rows() * L.law_len() * r + location;
}

std::string file_hash(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot read");
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return text_hash(bytes.str());
}

}  // namespace empcc
