#include "emit/emit.hpp"

#include "emit/embedded_files.hpp"
#include "emit/render.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/text.hpp"
#include "core/tolerances.hpp"
#include "empcc_pwa.h"  // runtime_c/: the status bits only (no EMPCC_REAL here)

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <sstream>

namespace empcc {

const char* const generator_version = EMPCC_VERSION;

namespace {

// A C literal that reads back as exactly the stored value: the float nearest v (%.9g, 'f')
// or v itself (%.17g). NaN, Inf and floats out of range are generation errors.
std::string real_literal(double v, bool dbl, const std::string& what) {
    if (!std::isfinite(v)) throw NumericalError("generate: " + what + " is " + std::to_string(v) + " (not finite)");
    char buf[40];
    if (dbl) {
        std::snprintf(buf, sizeof buf, "%.17g", v);
    } else {
        const float f = static_cast<float>(v);
        if (!std::isfinite(f)) throw NumericalError("generate: " + what + " = " + std::to_string(v) + " overflows float");
        std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(f));
    }
    std::string s = buf;
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return dbl ? s : s + "f";
}

// Rows of `per_line` entries, indented, comma-separated.
template <class Format>
std::string write_array(std::size_t n, std::size_t per_line, const Format& entry) {
    std::string out;
    for (std::size_t i = 0; i < n; ++i) {
        if (i % per_line == 0) out += i ? ",\n    " : "    ";
        else out += ", ";
        out += entry(i);
    }
    return out;
}

}  // namespace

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
    const bool ok = !p.empty() && std::isalpha(static_cast<unsigned char>(p[0])) &&
                    std::all_of(p.begin(), p.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
    if (!ok) throw OptionError("--prefix = '" + p + "': must be a C identifier starting with a letter ([A-Za-z][A-Za-z0-9_]*)");
    if (p.size() > 24) throw OptionError("--prefix = '" + p + "': at most 24 characters");
}

namespace {

std::string upper(std::string s) {
    for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

std::string fmt(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

}  // namespace

// Against the stored plane (float a, b plus their residues, each at most u |a_i|, u |b|), the
// float a theta - b is off by at most gamma_(N+1) (|a| |theta| + |b|) (N products and N sums,
// Higham's bound, u = 2^-24) plus u (|a| |theta| + |b|) of the residues: (N + 2) u to first
// order. The factor 1 + 2^-10 covers the second-order terms (~1e-6 relative) and the
// rounding of the bound's own float evaluation at run time ((N + 2) u relative).
float float_test_factor(std::size_t n_theta) {
    const double factor = (static_cast<double>(n_theta) + 2) * std::ldexp(1.0, -24) * (1 + std::ldexp(1.0, -10));
    return std::nextafter(static_cast<float>(factor), std::numeric_limits<float>::infinity());
}

double float_test_tolerance(const std::vector<Hyperplane>& planes, const ParamBox& box) {
    const Eigen::ArrayXd theta_max = box.lo.cwiseAbs().cwiseMax(box.hi.cwiseAbs()).array();
    double m = 0;
    for (const Hyperplane& h : planes) m = std::max(m, (h.a.transpose().array().abs() * theta_max).sum() + std::abs(h.b));
    const double tol = float_test_factor(static_cast<std::size_t>(box.lo.size())) * m;
    return std::nextafter(static_cast<float>(tol), std::numeric_limits<float>::infinity());
}

PlaneResidues plane_residues(const std::vector<Hyperplane>& planes, const ParamBox& box) {
    PlaneResidues r;
    std::vector<double> x;
    double largest = 0;
    for (const Hyperplane& h : planes)
        for (Eigen::Index j = 0; j <= h.a.size(); ++j) {
            const double v = j < h.a.size() ? h.a(j) : h.b;
            x.push_back(v - static_cast<double>(static_cast<float>(v)));
            largest = std::max(largest, std::abs(x.back()));
        }
    // the largest power of two with largest / scale <= 32767, and at most 1 (no residues: 1)
    int e = 0;
    if (largest > 0) std::frexp(largest / 32767, &e);
    r.scale = std::ldexp(1.0, std::min(e, 0));
    for (const double v : x) r.q.push_back(static_cast<std::int16_t>(std::lround(v / r.scale)));
    // each stored residue is within scale / 2 of its own: |a theta - b| off by that times
    // (|theta|max summed + 1)
    if (largest > 0) r.error = r.scale / 2 * (box.lo.cwiseAbs().cwiseMax(box.hi.cwiseAbs()).sum() + 1);
    return r;
}

namespace {

// The power of two that scales m below 2^bits: m 2^f < 2^bits (bits for m = 0).
int frac_bits(double m, int bits) {
    if (!(m > 0)) return bits;
    int e = 0;
    std::frexp(m, &e);  // m < 2^e
    return bits - e;
}

// The bits X of theta's q31 values, |x_i| < 2^X: 29, less for many parameters, so that the plane
// test's 32-bit sum of the middle products, at most (2^29 + d 2^15) / 2 + d (2^X + 2^15) / 2
// (empcc_q31_below), stays below 2^31.
int theta_bits(std::size_t d) {
    int X = 29;
    const double n = static_cast<double>(d);
    while (X > 16 && (std::ldexp(1, 29) + n * 0x1p15) / 2 + n * (std::ldexp(1, X) + 0x1p15) / 2 >= 0x1p31) --X;
    return X;
}

// x rounded to an integer, half up (x + 0.5 would itself round for |x| >= 2^52, where x is one).
double round_half_up(double x) { return std::abs(x) >= 0x1p52 ? x : std::floor(x + 0.5); }

// v 2^frac rounded (mode -1: down, 0: to nearest, half up, +1: up) as an integer; NumericalError
// naming what when it does not fit `bits` signed bits.
long long scaled(double v, int frac, int mode, int bits, const std::string& what) {
    const double x = std::ldexp(v, frac);
    const double r = mode < 0 ? std::floor(x) : mode > 0 ? std::ceil(x) : round_half_up(x);
    if (!(std::abs(r) < std::ldexp(1.0, bits - 1)))
        throw NumericalError("generate --real q31: " + what + " = " + std::to_string(v) + " does not fit " +
                             std::to_string(bits) + "-bit fixed point");
    return static_cast<long long>(r);
}

}  // namespace

FixedFormat fixed_format(const ParamBox& box, double u_scale) {
    FixedFormat f;
    const int X = theta_bits(static_cast<std::size_t>(box.lo.size()));
    for (Eigen::Index i = 0; i < box.lo.size(); ++i) f.theta_frac.push_back(frac_bits(std::max(std::abs(box.lo(i)), std::abs(box.hi(i))), X));
    f.u_frac = frac_bits(u_scale, 30);
    return f;
}

FixedPlanes fixed_planes(const std::vector<Hyperplane>& planes, const ParamBox& box, const FixedFormat& f) {
    const std::size_t d = f.theta_frac.size();
    double x_sum = 1;  // sum |x_i| over the box, + 1
    for (std::size_t i = 0; i < d; ++i) {
        const Eigen::Index j = static_cast<Eigen::Index>(i);
        x_sum += std::ldexp(std::max(std::abs(box.lo(j)), std::abs(box.hi(j))), f.theta_frac[i]);
    }
    const auto residue = [](double exact, double rounded) {  // exact - rounded is exact in double
        return static_cast<std::int16_t>(std::clamp(round_half_up((exact - rounded) * 65536), -32768.0, 32767.0));
    };
    FixedPlanes out;
    for (std::size_t k = 0; k < planes.size(); ++k) {
        const Hyperplane& h = planes[k];
        double sum = 0;
        for (std::size_t i = 0; i < d; ++i) sum += std::abs(std::ldexp(h.a(static_cast<Eigen::Index>(i)), -f.theta_frac[i]));
        if (!(sum > 0)) throw std::logic_error("emit: tree plane " + std::to_string(k) + " has no normal");
        int E = frac_bits(sum, 29);
        if (std::abs(h.b) > 0) E = std::min(E, frac_bits(std::abs(h.b), 60));
        for (std::size_t i = 0; i <= d; ++i) {
            const double exact = i < d ? std::ldexp(h.a(static_cast<Eigen::Index>(i)), E - f.theta_frac[i]) : std::ldexp(h.b, E);
            const double rounded = round_half_up(exact);
            out.residues.push_back(residue(exact, rounded));
            if (i == d) {
                out.b.push_back(static_cast<std::int64_t>(rounded));
                continue;
            }
            const long long a = static_cast<long long>(rounded);  // = hi 2^16 + lo, lo in [-2^15, 2^15)
            const long long lo = ((a % 65536) + 65536 + 32768) % 65536 - 32768;
            out.a.push_back(static_cast<std::int16_t>((a - lo) / 65536));
            out.a.push_back(static_cast<std::int16_t>(lo));
        }
        out.error = std::max(out.error, std::ldexp(x_sum, -16 - E));
    }
    return out;
}

namespace {

using Values = std::map<std::string, std::string>;

// The most a stored plane (float plus residues, or q31 with its residues) may be off the
// generator's over the box (the tolerance policy's).
constexpr double max_plane_error = Tolerances::stored_plane;

// The tree as the runtime stores it (empcc_pwa.h, EMPCC_NODE_*): the nodes in pre-order, each
// two entries (plane << 2 | kind, one child's code or both leaves' laws packed) or three (both
// leaves' codes, when the laws do not fit half an index).
struct FlatTree {
    std::vector<std::uint64_t> entries;
    std::uint64_t root = 0;
};

// The flat tree with indices of `bits` bits; empty if they cannot hold it.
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
        if (!leaves && next != static_cast<int>(k) + 1) throw std::logic_error("emit: the tree's nodes are not in pre-order");
    }
    const std::uint64_t n_tree = offset[n];
    if (n_tree + n_laws > max) return std::nullopt;
    const auto code = [&](int child) {
        return child >= 0 ? offset[static_cast<std::size_t>(child)] : n_tree + static_cast<std::uint64_t>(PointLocationTree::leaf_of(child));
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

// Sizes of the emitted tables. C has no empty arrays: a tree that is one leaf keeps one unused
// plane, a partition without laws one unused law.
struct Layout {
    Real real = Real::Float;
    bool dbl = false;  // real == Real::Double
    bool q31 = false;  // real == Real::Q31
    bool wide = false;  // 32-bit indices
    std::size_t d = 0, n_nodes = 0, n_laws = 0, n_planes = 0;
    FlatTree flat;
    FixedFormat fixed;  // q31
    std::size_t plane_rows() const { return std::max<std::size_t>(n_planes, 1); }
    // the runtime reads a node's entries without bounds checks: 2 more after the last node
    std::size_t tree_rows() const { return flat.entries.size() + 2; }
    std::size_t law_rows() const { return std::max<std::size_t>(n_laws, 1); }
    std::size_t plane_len() const { return q31 ? d : d + 1; }       // a, b (q31: b apart, in 64 bits)
    std::size_t law_len() const { return q31 ? 2 * d + 2 : 2 * d + 1; }  // K0, u_c, c (q31: K, c, y_c, shift)
};

Layout layout_of(const PointLocationTree& tree, const FirstMovePartition& fm, const ControllerInfo& info, Real real) {
    Layout L;
    L.real = real;
    L.dbl = real == Real::Double;
    L.q31 = real == Real::Q31;
    L.d = static_cast<std::size_t>(info.box.lo.size());
    L.n_nodes = tree.nodes.size();
    L.n_laws = fm.laws.size();
    L.n_planes = tree.planes.size();
    // u0's q31 format holds every u in [-u_scale, u_scale], u_safe included
    if (!(info.u_safe >= info.u_min && info.u_safe <= info.u_max)) throw std::logic_error("emit: u_safe outside [u_min, u_max]");
    if (L.q31) L.fixed = fixed_format(info.box, u_scale(info.u_min, info.u_max));
    if (std::optional<FlatTree> f = flatten(tree, L.n_laws, 16)) {
        L.flat = std::move(*f);
    } else if (std::optional<FlatTree> w = flatten(tree, L.n_laws, 32)) {
        L.wide = true;
        L.flat = std::move(*w);
    } else {
        throw NumericalError("generate: tree too large for 32-bit indices");
    }
    return L;
}

// Names, sizes and scalars shared by the templates; the status bits as the runtime defines them.
Values header_values(const PointLocationTree& tree, const ControllerInfo& info, const EmitOptions& opt, const Layout& L) {
    Values v;
    v["PREFIX"] = opt.prefix;
    v["PREFIX_UPPER"] = v["GUARD"] = upper(opt.prefix);
    v["VERSION"] = generator_version;
    v["INPUT_NAME"] = c_comment_text(info.input_name);
    v["INPUT_HASH"] = info.input_hash;
    v["FORMULATION_HASH"] = info.formulation_hash;
    v["REAL"] = L.q31 ? "int32_t" : L.dbl ? "double" : "float";
    v["REAL_DOC"] = L.q31 ? "int32_t, fixed point (q31): the formats below" : v["REAL"];
    v["INDEX_T"] = L.wide ? "uint32_t" : "uint16_t";
    v["N_THETA"] = std::to_string(L.d);
    v["TS"] = real_literal(info.Ts, L.dbl || L.q31, "Ts");
    if (L.q31) {  // the force range rounded inwards: every u0 returned lies within the true one
        const int g = L.fixed.u_frac;
        v["U_MIN"] = std::to_string(scaled(info.u_min, g, +1, 32, "u_min"));
        v["U_MAX"] = std::to_string(scaled(info.u_max, g, -1, 32, "u_max"));
        v["U_SAFE"] = std::to_string(std::clamp(scaled(info.u_safe, g, 0, 32, "u_safe"), scaled(info.u_min, g, +1, 32, "u_min"),
                                                scaled(info.u_max, g, -1, 32, "u_max")));
        v["ALPHA"] = info.jog ? std::to_string(scaled(info.alpha, L.fixed.theta_frac.back(), 0, 32, "alpha")) : "0";
    } else {
        v["U_MIN"] = real_literal(info.u_min, L.dbl, "u_min");
        v["U_MAX"] = real_literal(info.u_max, L.dbl, "u_max");
        v["U_SAFE"] = real_literal(info.u_safe, L.dbl, "u_safe");
        v["ALPHA"] = real_literal(info.alpha, L.dbl, "alpha");
    }
    v["DEPTH"] = std::to_string(tree.depth);
    v["REGIONS"] = std::to_string(info.regions);
    v["MERGED"] = std::to_string(info.merged_regions);
    v["LAWS"] = std::to_string(L.n_laws);
    v["NODES"] = std::to_string(L.n_nodes);
    v["PLANES"] = std::to_string(L.n_planes);
    v["ROOT"] = std::to_string(L.flat.root);
    v["TREE_ENTRIES"] = std::to_string(L.flat.entries.size());
    v["STATUS_OK"] = std::to_string(EMPCC_STATUS_OK);
    v["STATUS_CLAMPED"] = std::to_string(EMPCC_STATUS_CLAMPED);
    v["STATUS_NO_REGION"] = std::to_string(EMPCC_STATUS_NO_REGION);
    v["STATUS_NONFINITE"] = std::to_string(EMPCC_STATUS_NONFINITE);
    v["STATUS_BAD_TABLE"] = std::to_string(EMPCC_STATUS_BAD_TABLE);
    v["TOLERANCES"] = info.tolerances;
    v["MIRROR"] = std::to_string(info.mirror_axis + 1);
    v["SYMMETRY_DOC"] =
        info.mirror_axis < 0
            ? " * Symmetry: none (the problem is not odd in theta, or generate --no-symmetry)."
            : " * Symmetry: the problem is odd, u0(-theta) = -u0(theta) (checked exactly on its matrices):\n"
              " * the tables cover theta[" + std::to_string(info.mirror_axis) + "] >= 0 and the runtime answers -u0(-theta) elsewhere.";
    v["FORMULATION"] = info.formulation.empty() ? " * Formulation: the input file's own; the tables are its exact explicit solution." : info.formulation;
    return v;
}

// The parameters, the reference (the crane's jog or a generic theta) and the example's use of it.
void reference_values(Values& v, const ControllerInfo& info, const Layout& L) {
    std::string params;
    for (std::size_t i = 0; i < L.d; ++i)
        params += (i ? "\n" : "") + std::string(" *   theta[") + std::to_string(i) + "] " + c_comment_text(info.parameters.at(i)) + ", in [" +
                  fmt(info.box.lo(static_cast<Eigen::Index>(i))) + ", " + fmt(info.box.hi(static_cast<Eigen::Index>(i))) + "]";
    v["PARAMETERS"] = params;
    std::string table;
    for (const auto& [dx, a] : info.alpha_table) table += (table.empty() ? "" : "\n") + std::string(" *   dx_max ") + fmt(dx) + " m -> alpha " + fmt(a);
    const std::string& P = v.at("PREFIX_UPPER");
    if (info.jog) {
        v["REFERENCE_DOC"] = " * Jog reference: w1 = " + P + "_MPC_ALPHA while the button is pressed, 0 when released\n"
                             " * (negated for the other direction). alpha = " + fmt(info.alpha) +
                             " m/s keeps the predicted stopping overshoot\n * at dx_max = " + fmt(info.dx_max) +
                             " m. For another dx_max, interpolate this map:\n" + table;
        if (!info.alpha_warning.empty()) v["REFERENCE_DOC"] += "\n * Warning: " + info.alpha_warning + ".";
        v["EXAMPLE_REFERENCE"] = "        theta[" + std::to_string(L.d - 1) + "] = button ? " + P + "_MPC_ALPHA : 0;  /* w1 */";
    } else {
        v["REFERENCE_DOC"] = " * theta as in the problem file (a generic mpQP; " + P + "_MPC_ALPHA is 0).";
        v["EXAMPLE_REFERENCE"] = "        (void)button;";
    }
}

// The worst stack per call that the firmware tests measure (targets/README.md: the frame of
// <prefix>_mpc_eval and the deepest chain of libgcc routines it calls, from the linked
// firmware's disassembly), for what they build: float and q31 tables on both targets
// with 4 parameters, compiled by arm-none-eabi-gcc 12.2.1 with the flags of
// targets/arm-none-eabi.cmake and the target's toolchain file. The tests fail when a
// measurement exceeds these.
struct MeasuredStack {
    Real real;
    const char* target;
    const char* macro;  // <PREFIX>_MPC_STACK_BYTES_<macro>
    const char* flags;
    int bytes, libgcc;
};
constexpr MeasuredStack measured_stack[] = {
    {Real::Float, "Cortex-M4F", "CORTEX_M4F", "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16", 72, 0},
    {Real::Float, "Cortex-M0+", "CORTEX_M0PLUS", "-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft", 176, 64},
    {Real::Q31, "Cortex-M0+", "CORTEX_M0PLUS", "-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft", 288, 0},
    {Real::Q31, "Cortex-M4F", "CORTEX_M4F", "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16", 184, 0},
};
constexpr std::size_t measured_stack_n_theta = 4;

// The code (runtime .text plus the libgcc routines fw_mpc_eval reaches in the linked firmware)
// that the firmware tests measure, as bounds: 4 parameters, the compiler and flags above.
// Measured: float 820-860 B on the M4F (no libgcc), 908-944 B plus 6,412 B of libgcc's soft
// float and double on the M0+; q31 1,044-1,076 B on the M4F, 1,268-1,288 B on the M0+ (no
// libgcc). The bounds leave some 10 % for other tables (the code folds table sizes into
// constants) and compiler releases; run_firmware.sh fails when a measurement exceeds one.
struct MeasuredCode {
    Real real;
    CodeTarget target;
    const char* name;   // "Cortex-M4F"
    const char* macro;  // <PREFIX>_MPC_CODE_BYTES_<macro>
    std::size_t bytes;
};
constexpr MeasuredCode measured_code[] = {
    {Real::Float, CodeTarget::CortexM4F, "Cortex-M4F", "CORTEX_M4F", 960},
    {Real::Float, CodeTarget::CortexM0Plus, "Cortex-M0+", "CORTEX_M0PLUS", 8192},
    {Real::Q31, CodeTarget::CortexM4F, "Cortex-M4F", "CORTEX_M4F", 1216},
    {Real::Q31, CodeTarget::CortexM0Plus, "Cortex-M0+", "CORTEX_M0PLUS", 1472},
};
// Any other target, number type or parameter count: the runtime compiled for x86-64 takes
// 784-1,863 B (gcc 12 -O2; float 1,365-1,400, double 784-786, q31 1,863), soft double on the
// Cortex-M 768-824 B plus its libgcc routines. 4 KiB bounds the runtime itself; a core without
// hardware for the number type adds its soft-float routines (6.4 KB on the M0+), which the
// firmware may hold already.
constexpr std::size_t stated_code_bytes = 4096;
constexpr const char* measured_stack_compiler = "arm-none-eabi-gcc 12.2.1 -Os -std=c99 -ffp-contract=off";

// The header's flash paragraph and the code figures as macros.
void flash_values(Values& v, const Layout& L, const TableBytes& b) {
    std::string doc = " * Flash: " + std::to_string(b.tables()) + " bytes of tables (planes " + std::to_string(b.planes) +
                      ", nodes " + std::to_string(b.nodes) + ", laws " + std::to_string(b.laws) + ", box " +
                      std::to_string(b.other) + ") and the code\n * (the runtime and the libgcc routines it calls),";
    std::string macros;
    bool any = false;
    for (const MeasuredCode& m : measured_code) {
        if (m.real != L.real || L.d != measured_stack_n_theta) continue;
        if (!any) doc += " as empcc's firmware tests bound it\n * (" + std::string(measured_stack_compiler) + "):";
        any = true;
        doc += "\n *   " + std::string(m.name) + ": at most " + std::to_string(m.bytes) + " bytes, " +
               std::to_string(b.tables() + m.bytes) + " in all;";
        macros += "#define " + v.at("GUARD") + "_MPC_CODE_BYTES_" + m.macro + " " + std::to_string(m.bytes) + "\n";
    }
    const CodeBytes other = code_bytes(L.real, L.d, CodeTarget::Other);
    doc += std::string(any ? "\n *  " : "") + " on other targets at most " + std::to_string(other.bytes) +
           " bytes (stated, not measured;\n * a core without hardware for " + real_name(L.real) +
           " arithmetic adds its soft-float routines).";
    v["FLASH"] = doc;
    v["CODE_MACROS"] = macros.empty() ? "" : "\n/* Flash of the code on the targets measured (see the top of this file), in bytes. */\n" + macros;
}

// How float tables decide the plane tests float cannot (the header's bit-exactness paragraph).
std::string near_plane_note(const Layout& L) {
    if (L.dbl) return "";
    return "\n * Float tables: a plane test float cannot decide (theta within its error bound of the plane) is\n"
           " * redone on the generator's plane (the planes plus their residues) with error-free float\n"
           " * products and sums (empcc_pwa.h: empcc_below_exactly): no double arithmetic, so a\n"
           " * single-precision FPU (Cortex-M4F) links no soft double. Without an FPU (__SOFTFP__,\n"
           " * Cortex-M0+) that test is done in soft double instead, which is faster there.";
}

// The header's stack paragraph, with the figures as macros for the tables the firmware tests
// measure.
void stack_values(Values& v, const Layout& L) {
    const std::string eval = v.at("PREFIX") + "_mpc_eval";
    const auto of_real = [&](const MeasuredStack& m) { return m.real == L.real; };
    const bool measured = L.d == measured_stack_n_theta && std::any_of(std::begin(measured_stack), std::end(measured_stack), of_real);
    const std::string n = std::to_string(measured_stack_n_theta), kind = L.q31 ? "q31" : "float";
    std::string doc = " * Stack: one frame of " + eval + " and the libgcc routines it calls; no recursion, no malloc,\n * no libc. ";
    if (measured)
        doc += "Worst case per call as empcc's firmware tests measure it for " + kind + " tables with\n * " + n +
               " parameters (as these), ";
    else
        doc += "Not measured for " + std::string(real_name(L.real)) + " tables with " + v.at("N_THETA") +
               " parameters (the frame that -fstack-usage\n * reports for " + eval +
               ", plus libgcc's part). empcc's firmware tests measure float and q31 tables\n * with " + n + " parameters, ";
    doc += std::string(measured_stack_compiler) + " and";
    std::string macros;
    for (const MeasuredStack& m : measured_stack) {
        if (measured && !of_real(m)) continue;
        doc += "\n *   " + std::string(m.target) + ", " + m.flags + ": " + std::to_string(m.bytes) + " bytes (" +
               std::to_string(m.libgcc) + " in libgcc" + (measured ? "" : std::string(", ") + real_name(m.real)) + ")";
        macros += "#define " + v.at("GUARD") + "_MPC_STACK_BYTES_" + m.macro + " " + std::to_string(m.bytes) + "\n";
    }
    if (measured)
        doc += "\n * (" + v.at("GUARD") + "_MPC_STACK_BYTES_* below). With another compiler or other flags: the frame that\n"
               " * -fstack-usage reports for " + eval + ", plus libgcc's part.";
    v["STACK"] = doc;
    v["STACK_MACROS"] = measured ? "\n/* Worst stack per call on the targets measured (see the top of this file), in bytes. */\n" + macros : "";
}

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
                  info.jog ? "domain" : "theta_min, theta_max", sum, real_name(real), error, max_plane_error);
    throw InputError(info.input_name + what);
}

// The planes a, b per row; for float tables also their rounding residues and the float test's
// error bound, for the runtime to redo tests that are too close to call in double (empcc_below).
void real_plane_tables(Values& v, const PointLocationTree& tree, const ControllerInfo& info, const Layout& L) {
    const std::size_t len = L.plane_rows() * L.plane_len();
    const auto entry = [&](std::size_t k) {
        if (L.n_planes == 0) return 0.0;
        const Hyperplane& h = tree.planes[k / L.plane_len()];
        const std::size_t j = k % L.plane_len();
        return j < L.d ? h.a(static_cast<Eigen::Index>(j)) : h.b;
    };
    v["PLANES_LEN"] = std::to_string(len);
    v["PLANES_DATA"] = write_array(len, L.plane_len(), [&](std::size_t k) {
        return real_literal(entry(k), L.dbl, "planes[" + std::to_string(k) + "]");
    });
    v["PLANES_DOC"] = "a (" + std::to_string(L.d) + " entries), b";
    v["PLANE_T"] = v.at("PREFIX") + "_real_t";
    v["PLANE_RESIDUES"] = "";
    const auto fields = [&](const std::string& residues, const std::string& tol, const std::string& err, const std::string& scale) {
        v["PLANE_FIELDS"] = "    .plane_residues = " + residues + ",";
        v["FLOAT_FIELDS"] = ",\n    .plane_tol = " + tol + ",\n    .plane_err = " + err + ",\n    .residue_scale = " + scale;
    };
    if (L.dbl) {
        fields("NULL", real_literal(0, true, "plane_tol"), real_literal(0, true, "plane_err"), real_literal(1, true, "residue_scale"));
        return;
    }
    const PlaneResidues r = plane_residues(tree.planes, info.box);
    if (!(r.error <= max_plane_error)) box_too_large(info, L.real, r.error);
    char scale_doc[64];
    std::snprintf(scale_doc, sizeof scale_doc, "%a, the plane within %.1e", r.scale, r.error);
    v["PLANE_RESIDUES"] = "/* per plane a - (float)a, b - (float)b in units of residue_scale (" + std::string(scale_doc) +
                          "):\n * planes + residues is the generator's plane */\n"
                          "static const int16_t " + v.at("PREFIX") + "_plane_residues[" + v.at("PLANES_LEN") + "] = {\n" +
                          write_array(len, L.plane_len(), [&](std::size_t k) {
                              return L.n_planes == 0 ? std::string("0") : std::to_string(r.q[k]);
                          }) + "\n};\n\n";
    fields(v.at("PREFIX") + "_plane_residues", real_literal(float_test_tolerance(tree.planes, info.box), false, "plane_tol"),
           real_literal(float_test_factor(L.d), false, "plane_err"), real_literal(r.scale, false, "residue_scale"));
}

// The box x_i = theta_i 2^f_i rounded inwards, so a clamped theta lies in the generator's box.
std::pair<std::vector<long long>, std::vector<long long>> fixed_box(const ParamBox& box, const FixedFormat& f) {
    std::vector<long long> lo, hi;
    for (Eigen::Index i = 0; i < box.lo.size(); ++i) {
        const int fi = f.theta_frac[static_cast<std::size_t>(i)];
        lo.push_back(scaled(box.lo(i), fi, +1, 32, "box_lo[" + std::to_string(i) + "]"));
        hi.push_back(scaled(box.hi(i), fi, -1, 32, "box_hi[" + std::to_string(i) + "]"));
    }
    return {lo, hi};
}

// The q31 plane tables of the tree (FixedPlanes), one unused plane if there is none (C has no
// empty arrays).
double fixed_plane_tables(Values& v, const PointLocationTree& tree, const ControllerInfo& info, const Layout& L) {
    FixedPlanes f = fixed_planes(tree.planes, info.box, L.fixed);
    if (L.n_planes == 0) {
        f.a.assign(2 * L.d, 0);
        f.b.assign(1, 0);
        f.residues.assign(L.d + 1, 0);
    }
    const std::vector<std::int16_t>& halves = f.a;
    const std::vector<std::int64_t>& B = f.b;
    const std::vector<std::int16_t>& R = f.residues;
    const std::string& p = v.at("PREFIX");
    v["PLANES_DOC"] = "A_i = a_i 2^-f_i 2^E rounded (" + std::to_string(L.d) +
                      " entries), E the plane's own scale, each as hi, lo: A_i = hi 2^16 + lo";
    v["PLANE_T"] = "int16_t";
    v["PLANES_LEN"] = std::to_string(halves.size());
    v["PLANES_DATA"] = write_array(halves.size(), 2 * L.d, [&](std::size_t k) { return std::to_string(halves[k]); });
    v["PLANE_RESIDUES"] = "/* per plane B = b 2^E rounded */\nstatic const int64_t " + p + "_plane_b[" + std::to_string(B.size()) + "] = {\n" +
                          write_array(B.size(), 4, [&](std::size_t k) { return "INT64_C(" + std::to_string(B[k]) + ")"; }) +
                          "\n};\n\n/* per plane the next 16 bits of A and B: 2^16 (a_i 2^-f_i 2^E - A_i), then 2^16 (b 2^E - B), rounded */\n"
                          "static const int16_t " + p + "_plane_residues[" + std::to_string(R.size()) + "] = {\n" +
                          write_array(R.size(), L.d + 1, [&](std::size_t k) { return std::to_string(R[k]); }) + "\n};\n\n";
    v["PLANE_FIELDS"] = "    .plane_b = " + p + "_plane_b,\n    .plane_residues = " + p + "_plane_residues,";
    v["FLOAT_FIELDS"] = "";
    return f.error;
}

// q31 laws: per law K_i = K0_i 2^(g - f_i) 2^s rounded, with the largest s <= 62 that keeps
// sum |K_i| within 2^30 + d/2, c_i = center_i 2^f_i rounded, y_c = the law at that c, 2^g,
// rounded, and s (empcc_q31_law). Returns the bound on |u0 - the double law clamped| over the
// box: 2^-g (1/2 for y_c, 1/2 for the final rounding, 1 for the inward-rounded force range,
// plus sum |K_i 2^-s - K0_i 2^(g - f_i)| max |x_i - c_i|).
double fixed_law_tables(Values& v, const FirstMovePartition& fm, const ControllerInfo& info, const Layout& L) {
    const auto [lo, hi] = fixed_box(info.box, L.fixed);
    const int g = L.fixed.u_frac;
    std::vector<long long> rows;
    double error = 0;
    for (std::size_t l = 0; l < L.n_laws; ++l) {
        const FirstMoveLaw& law = fm.laws[l];
        const std::string what = "law " + std::to_string(l);
        std::vector<long long> c(L.d);
        Eigen::VectorXd c_theta(static_cast<Eigen::Index>(L.d));
        double sum = 0;
        for (std::size_t i = 0; i < L.d; ++i) {
            const Eigen::Index j = static_cast<Eigen::Index>(i);
            c[i] = scaled(law.center(j), L.fixed.theta_frac[i], 0, 32, what + " centre[" + std::to_string(i) + "]");
            c_theta(j) = std::ldexp(static_cast<double>(c[i]), -L.fixed.theta_frac[i]);
            sum += std::abs(std::ldexp(law.K0(j), g - L.fixed.theta_frac[i]));
        }
        const int shift = sum > 0 ? std::min(62, frac_bits(sum, 30)) : 0;
        if (shift < 0)
            throw NumericalError("generate --real q31: " + what + "'s gain (sum |K0_i| max |theta_i| = " + std::to_string(sum) +
                                 " units of u0's resolution) is too large for 64-bit sums");
        double e = 2 + (shift > 0 ? 0 : -0.5);  // no final rounding without a shift
        for (std::size_t i = 0; i < L.d; ++i) {
            const double exact = std::ldexp(law.K0(static_cast<Eigen::Index>(i)), g - L.fixed.theta_frac[i] + shift);
            const double K = round_half_up(exact);
            rows.push_back(static_cast<long long>(K));
            const double d_max = static_cast<double>(std::max(std::llabs(hi[i] - c[i]), std::llabs(lo[i] - c[i])));
            e += std::ldexp(std::abs(exact - K), -shift) * d_max;
        }
        rows.insert(rows.end(), c.begin(), c.end());
        rows.push_back(scaled(law.at(c_theta), g, 0, 32, what + " at its centre"));
        rows.push_back(shift);
        error = std::max(error, std::ldexp(e, -g));
    }
    if (L.n_laws == 0) rows.assign(L.law_len(), 0);  // one unused law
    v["LAWS_DOC"] = "y = y_c + round(K (x - c) 2^-s): K (" + std::to_string(L.d) + " entries), c (" + std::to_string(L.d) +
                    " entries), y_c, s";
    v["LAWS_LEN"] = std::to_string(rows.size());
    v["LAWS_DATA"] = write_array(rows.size(), L.law_len(), [&](std::size_t k) { return std::to_string(rows[k]); });
    return error * (1 + 1e-12);  // the bound's own double rounding
}

// The tree, flattened (FlatTree).
void node_tables(Values& v, const Layout& L) {
    v["TREE_LEN"] = std::to_string(L.tree_rows());
    v["TREE_DATA"] = write_array(L.tree_rows(), 16, [&](std::size_t k) {
        return std::to_string(k < L.flat.entries.size() ? L.flat.entries[k] : 0) + "u";
    });
}

// Per law K0, u_c, c. u_c is the law at c as stored: c rounded to float moves by ~1e-7, which
// sliver laws (|K0| ~ 7e6 at c = 5) turn into 0.7 N if u_c is taken at the unrounded c.
void real_law_tables(Values& v, const FirstMovePartition& fm, const Layout& L) {
    const std::size_t len = L.law_rows() * L.law_len();
    v["LAWS_DOC"] = "u0 = u_c + K0 (theta - c): K0 (" + std::to_string(L.d) + " entries), u_c, c (" + std::to_string(L.d) + " entries)";
    v["LAWS_LEN"] = std::to_string(len);
    v["LAWS_DATA"] = write_array(len, L.law_len(), [&](std::size_t k) {
        if (L.n_laws == 0) return real_literal(0, L.dbl, "laws");
        const FirstMoveLaw& l = fm.laws[k / L.law_len()];
        const std::size_t j = k % L.law_len();
        const Eigen::VectorXd c = L.dbl ? l.center : Eigen::VectorXd(l.center.cast<float>().cast<double>());
        const double x = j < L.d ? l.K0(static_cast<Eigen::Index>(j)) : j == L.d ? l.at(c) : c(static_cast<Eigen::Index>(j - L.d - 1));
        return real_literal(x, L.dbl, "laws[" + std::to_string(k) + "]");
    });
}

TableBytes table_bytes(const Layout& L) {
    const std::size_t r = L.dbl ? 8 : 4, ix = L.wide ? 4 : 2;
    TableBytes b;
    b.planes = L.plane_rows() * L.plane_len() * (L.dbl ? r : r + 2);  // float, q31 (A as two int16): with the 16-bit residues
    if (L.q31) b.planes += L.plane_rows() * (8 + 2);                    // B, 64 bits, and its residue
    b.nodes = L.tree_rows() * ix;
    b.laws = L.law_rows() * L.law_len() * r;
    b.other = 2 * L.d * r;
    return b;
}

// What a plane test and u0 need to be as written (the header's paragraph after the tables'
// sizes), the runtime's type and entry point, and for q31 the formats.
void exactness_values(Values& v, const Layout& L, const FixedAccuracy& acc, const ControllerInfo& info) {
    const std::string& P = v.at("GUARD");
    v["RUNTIME_TYPE"] = L.q31 ? "#define EMPCC_Q31 1" : "#define EMPCC_REAL " + v.at("PREFIX") + "_real_t";
    v["STRUCT"] = L.q31 ? "empcc_pwa_q31" : "empcc_pwa";
    v["EVAL"] = L.q31 ? "empcc_pwa_q31_eval" : "empcc_pwa_eval";
    v["FIXED_POINT"] = "";
    if (!L.q31) {
        v["EXACTNESS"] =
            " * Bit-exact results (u0 as empcc computed it on the host, where `empcc verify` checks the\n"
            " * controller) need IEEE " + v.at("REAL") + " arithmetic rounded to nearest, in the order written: compile\n"
            " * " + v.at("PREFIX") + "_mpc.c without fused multiply-add contraction (GCC, Clang: -ffp-contract=off, which\n"
            " * the generated CMakeLists.txt sets) and without -ffast-math or -ffinite-math-only (empcc_pwa.h\n"
            " * refuses them with #error)." + near_plane_note(L);
        return;
    }
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  " * further than %.1e from its plane (a theta - b, unit normals; closer, the tree serves theta on\n"
                  " * either side), and u0 is within %.2e (%.1e of max |u|) of the double law's value,\n"
                  " * clamped into [U_MIN, U_MAX], at the same theta.",
                  acc.plane_error, acc.law_error, acc.law_error / u_scale(info.u_min, info.u_max));
    v["EXACTNESS"] =
        " * Fixed point (q31): theta[i] = x_i 2^-" + P + "_MPC_THETA<i>_FRAC_BITS and u0 = y 2^-" + P + "_MPC_U_FRAC_BITS,\n"
        " * x_i and y int32_t (" + v.at("PREFIX") + "_mpc_config.h). Integers only: no floating-point operation, no libgcc\n"
        " * call, the same u0 on every C99 compiler. NaN and Inf cannot occur (" + P + "_MPC_NONFINITE is never\n"
        " * returned). Against the generator's double tables, bounds over the box: a plane test is exact\n" + std::string(buf);
    std::string macros = "\n/* Fixed-point formats (empcc generate --real q31): theta[i] = x_i 2^-" + P + "_MPC_THETA<i>_FRAC_BITS,\n"
                         " * u0 = y 2^-" + P + "_MPC_U_FRAC_BITS; U_MIN, U_MAX, U_SAFE in units of u0, ALPHA in those of\n"
                         " * theta[" + std::to_string(L.d - 1) + "], the box rounded inwards. */\n";
    for (std::size_t i = 0; i < L.d; ++i)
        macros += "#define " + P + "_MPC_THETA" + std::to_string(i) + "_FRAC_BITS " + std::to_string(L.fixed.theta_frac[i]) + "\n";
    std::string list;
    for (std::size_t i = 0; i < L.d; ++i) list += (i ? ", " : "") + std::to_string(L.fixed.theta_frac[i]);
    macros += "#define " + P + "_MPC_THETA_FRAC_BITS_LIST " + list + " /* the above, as an initialiser */\n";
    macros += "#define " + P + "_MPC_U_FRAC_BITS " + std::to_string(L.fixed.u_frac) + "\n";
    v["FIXED_POINT"] = macros;
}

}  // namespace

std::vector<GeneratedFile> emit_controller(const PointLocationTree& tree, const FirstMovePartition& fm,
                                           const ControllerInfo& info, const EmitOptions& opt, TableBytes* bytes,
                                           FixedAccuracy* accuracy) {
    check_prefix(opt.prefix);
    const Layout L = layout_of(tree, fm, info, opt.real);
    Values v = header_values(tree, info, opt, L);
    reference_values(v, info, L);
    stack_values(v, L);
    FixedAccuracy acc;
    if (L.q31) {
        const auto [lo, hi] = fixed_box(info.box, L.fixed);
        v["BOX_LO"] = write_array(L.d, L.d, [&](std::size_t i) { return std::to_string(lo[i]); });
        v["BOX_HI"] = write_array(L.d, L.d, [&](std::size_t i) { return std::to_string(hi[i]); });
        acc.plane_error = fixed_plane_tables(v, tree, info, L);
        if (!(acc.plane_error <= max_plane_error)) box_too_large(info, L.real, acc.plane_error);
        acc.law_error = fixed_law_tables(v, fm, info, L);
    } else {
        v["BOX_LO"] = write_array(L.d, L.d, [&](std::size_t i) {
            return real_literal(info.box.lo(static_cast<Eigen::Index>(i)), L.dbl, "box_lo[" + std::to_string(i) + "]");
        });
        v["BOX_HI"] = write_array(L.d, L.d, [&](std::size_t i) {
            return real_literal(info.box.hi(static_cast<Eigen::Index>(i)), L.dbl, "box_hi[" + std::to_string(i) + "]");
        });
        real_plane_tables(v, tree, info, L);
        real_law_tables(v, fm, L);
    }
    exactness_values(v, L, acc, info);
    node_tables(v, L);
    if (accuracy) *accuracy = acc;
    TableBytes b = table_bytes(L);
    b.code = code_bytes(opt.real, L.d, opt.target).bytes;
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

CodeTarget parse_target(const std::string& name) {
    for (CodeTarget t : {CodeTarget::CortexM4F, CodeTarget::CortexM0Plus, CodeTarget::Other})
        if (name == target_name(t)) return t;
    throw OptionError("--target " + name + ": must be cortex-m4f, cortex-m0plus or other");
}

const char* target_name(CodeTarget t) {
    switch (t) {
        case CodeTarget::CortexM4F: return "cortex-m4f";
        case CodeTarget::CortexM0Plus: return "cortex-m0plus";
        case CodeTarget::Other: return "other";
    }
    return "?";
}

CodeBytes code_bytes(Real real, std::size_t n_theta, CodeTarget target) {
    for (const MeasuredCode& m : measured_code)
        if (m.real == real && m.target == target && n_theta == measured_stack_n_theta)
            return {m.bytes, true, std::string(m.name) + " code, bounding empcc's firmware tests' measurement"};
    return {stated_code_bytes, false, std::string("code on ") + (target == CodeTarget::Other ? "other targets" : target_name(target)) +
                                          ", a stated bound (not measured)"};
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

std::size_t min_table_bytes(std::size_t laws, std::size_t d, Real real) {
    Layout L;
    L.d = d;
    L.n_laws = laws;
    L.q31 = real == Real::Q31;
    const std::size_t r = real == Real::Double ? 8 : 4;
    return L.law_rows() * L.law_len() * r + (laws > 0 ? laws - 1 : 0) * 2 * sizeof(std::uint16_t);
}

std::string file_hash(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot read");
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return text_hash(bytes.str());
}

}  // namespace empcc
