// The header's document: the values of its paragraphs, and the code and stack figures the
// firmware tests measure.
#include "emit/emit_internal.hpp"
#include "emit/render.hpp"

#include "core/error.hpp"
#include "core/text.hpp"
#include "empcc_pwa.h"  // runtime_c/: the status bits only (no EMPCC_REAL here)

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <stdexcept>

namespace empcc {

namespace {

std::string fmt(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

// The worst stack per call that the firmware tests measure (targets/README.md: the frame of
// <prefix>_mpc_eval and the deepest chain of libgcc routines it calls, from the linked
// firmware's disassembly), for what they build: float and q31 tables on both targets
// with 4 parameters, compiled by arm-none-eabi-gcc 12.2.1 with the flags of
// targets/arm-none-eabi.cmake and the target's toolchain file. The tests fail when a
// measurement exceeds these.
// A lattice's frame holds every law's value besides: bytes plus 4 per law.
struct MeasuredStack {
    Real real;
    bool lattice;
    const char* target;
    const char* macro;  // <PREFIX>_MPC_STACK_BYTES_<macro>
    const char* flags;
    int bytes, libgcc;
};
constexpr MeasuredStack measured_stack[] = {
    {Real::Float, false, "Cortex-M4F", "CORTEX_M4F", "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16", 72, 0},
    {Real::Float, false, "Cortex-M0+", "CORTEX_M0PLUS", "-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft", 176, 64},
    {Real::Q31, false, "Cortex-M0+", "CORTEX_M0PLUS", "-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft", 288, 0},
    {Real::Q31, false, "Cortex-M4F", "CORTEX_M4F", "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16", 184, 0},
    // lattices, besides 4 bytes per law (measured without facets and with 32: float 76 and 88 on
    // the M4F, 148 and 208 on the M0+; q31 148 and 216 on the M4F, 188 without facets on the M0+,
    // where the facet test's frame adds 64 bytes in the trees)
    {Real::Float, true, "Cortex-M4F", "CORTEX_M4F", "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16", 96, 0},
    {Real::Float, true, "Cortex-M0+", "CORTEX_M0PLUS", "-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft", 224, 64},
    {Real::Q31, true, "Cortex-M0+", "CORTEX_M0PLUS", "-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft", 256, 0},
    {Real::Q31, true, "Cortex-M4F", "CORTEX_M4F", "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16", 224, 0},
};
constexpr std::size_t measured_stack_n_theta = 4;

// The code (runtime .text plus the libgcc routines fw_mpc_eval reaches in the linked firmware)
// that the firmware tests measure, as bounds: 4 parameters, the compiler and flags above.
// Measured: float 820-860 B on the M4F (no libgcc), 908-944 B plus 6,412 B of libgcc's soft
// float and double on the M0+; q31 1,044-1,076 B on the M4F, 1,268-1,288 B on the M0+ (no
// libgcc). The bounds leave some 10 % for other tables (the code folds table sizes into
// constants) and compiler releases; run_firmware.sh fails when a measurement exceeds one.
// Lattices: float 516-884 B on the M4F (without facets and with 32), 560-980 B plus 2,712-6,412
// B of libgcc on the M0+; q31 772 B on the M4F, 924 B on the M0+ (without facets; a facet test
// adds the plane test, some 300 B in the trees).
struct MeasuredCode {
    Real real;
    bool lattice;
    CodeTarget target;
    const char* name;  // "Cortex-M4F"
    const char* macro;  // <PREFIX>_MPC_CODE_BYTES_<macro>
    std::size_t bytes;
};
constexpr MeasuredCode measured_code[] = {
    {Real::Float, false, CodeTarget::CortexM4F, "Cortex-M4F", "CORTEX_M4F", 960},
    {Real::Float, false, CodeTarget::CortexM0Plus, "Cortex-M0+", "CORTEX_M0PLUS", 8192},
    {Real::Q31, false, CodeTarget::CortexM4F, "Cortex-M4F", "CORTEX_M4F", 1216},
    {Real::Q31, false, CodeTarget::CortexM0Plus, "Cortex-M0+", "CORTEX_M0PLUS", 1472},
    {Real::Float, true, CodeTarget::CortexM4F, "Cortex-M4F", "CORTEX_M4F", 1024},
    {Real::Float, true, CodeTarget::CortexM0Plus, "Cortex-M0+", "CORTEX_M0PLUS", 8192},
    {Real::Q31, true, CodeTarget::CortexM4F, "Cortex-M4F", "CORTEX_M4F", 1216},
    {Real::Q31, true, CodeTarget::CortexM0Plus, "Cortex-M0+", "CORTEX_M0PLUS", 1472},
};
// Any other target, number type or parameter count: the runtime compiled for x86-64 takes
// 784-1,863 B (gcc 12 -O2; float 1,365-1,400, double 784-786, q31 1,863), soft double on the
// Cortex-M 768-824 B plus its libgcc routines. 4 KiB bounds the runtime itself; a core without
// hardware for the number type adds its soft-float routines (6.4 KB on the M0+), which the
// firmware may hold already.
constexpr std::size_t stated_code_bytes = 4096;
constexpr const char* measured_stack_compiler = "arm-none-eabi-gcc 12.2.1 -Os -std=c99 -ffp-contract=off";

}  // namespace

namespace emit_detail {

std::string paragraph(const DocParagraph& p, const Values& header) {
    if (p.name.empty()) return "";
    Values v = header;
    for (const auto& [key, value] : p.values)
        if (!v.emplace(key, value).second)
            throw std::logic_error("emit: " + p.name + ": @" + key + "@ is the header's");
    const std::string text = render_doc(p.name, v);
    return p.wrap ? wrap_comment(text) : text;
}

// Names, sizes and scalars shared by the templates; the status bits as the runtime defines them.
Values header_values(const ControllerInfo& info, const EmitOptions& opt, const Layout& L) {
    Values v;
    v["PREFIX"] = opt.prefix;
    v["PREFIX_UPPER"] = v["GUARD"] = prefix_guard(opt.prefix);
    v["VERSION"] = generator_version;
    // The input file's name, escaped where it enters the header: for comments and a string literal.
    v["INPUT_NAME"] = c_comment_text(info.input_name);
    v["INPUT_NAME_STRING"] = c_string_text(info.input_name);
    v["INPUT_HASH"] = info.input_hash;
    v["FORMULATION_HASH"] = info.formulation_hash;
    v["FORMULATION_FILE"] = c_string_text(info.formulation_file);
    v["REAL_NAME"] = real_name(L.real);
    std::string tolerances;
    for (const auto& [name, value] : info.tolerance_facts)
        tolerances += "#define " + prefix_guard(opt.prefix) + "_MPC_" + name + " " + exact_text(value) + "\n";
    v["TOLERANCE_MACROS"] =
        tolerances.empty()
            ? ""
            : "/* Key values of the tolerance policy (the header's list), relative to max(|U_MIN|, |U_MAX|). */\n" +
                  tolerances;
    v["REAL"] = L.q31 ? "int32_t" : L.dbl ? "double" : "float";
    v["REAL_DOC"] = L.q31 ? "int32_t, fixed point (q31): the formats below" : v["REAL"];
    v["INDEX_T"] = L.wide ? "uint32_t" : "uint16_t";
    v["N_THETA"] = std::to_string(L.d);
    v["TS"] = real_literal(info.Ts, L.dbl || L.q31, "Ts");
    if (L.q31) {  // the force range rounded inwards: every u0 returned lies within the true one
        const int g = L.fixed.u_frac;
        v["U_MIN"] = std::to_string(scaled(info.u_min, g, +1, 32, "u_min"));
        v["U_MAX"] = std::to_string(scaled(info.u_max, g, -1, 32, "u_max"));
        v["U_SAFE"] =
            std::to_string(std::clamp(scaled(info.u_safe, g, 0, 32, "u_safe"), scaled(info.u_min, g, +1, 32, "u_min"),
                                      scaled(info.u_max, g, -1, 32, "u_max")));
    } else {
        v["U_MIN"] = real_literal(info.u_min, L.dbl, "u_min");
        v["U_MAX"] = real_literal(info.u_max, L.dbl, "u_max");
        v["U_SAFE"] = real_literal(info.u_safe, L.dbl, "u_safe");
    }
    std::string constants;
    for (const NamedConstant& c : info.constants) {
        std::string what = c.name;
        for (char& ch : what) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        const std::string value = L.q31
                                      ? std::to_string(scaled(c.value, L.fixed.theta_frac.at(c.q31_theta), 0, 32, what))
                                      : real_literal(c.value, L.dbl, what);
        constants += "#define " + v.at("GUARD") + "_MPC_" + c.name + " " + value +
                     (c.comment.empty() ? "" : "        /* " + c.comment + " */") + "\n";
    }
    v["CONSTANTS"] = constants;
    v["DEPTH"] = std::to_string(L.depth);
    v["REGIONS"] = std::to_string(info.regions);
    v["MERGED"] = std::to_string(info.merged_regions);
    v["LAWS"] = std::to_string(L.n_laws);
    v["NODES"] = std::to_string(L.n_nodes);
    v["PLANES"] = std::to_string(L.n_planes);
    v["ROOT"] = std::to_string(L.flat.root);
    v["TREE_ENTRIES"] = std::to_string(L.flat.entries.size());
    v["TERMS"] = std::to_string(L.n_terms);
    v["ENTRIES"] = std::to_string(L.n_entries);
    v["REPRESENTATION"] = L.lattice ? "lattice" : "tree";
    v["TABLES_OPTION"] = c_string_text(info.tables_option);
    v["MAX_OPERATIONS"] = std::to_string(info.max_operations);
    v["CHOICE_BUDGET"] = std::to_string(info.flash_budget);
    const WorstCase w = L.lattice ? lattice_worst_case(L.n_planes, L.n_laws, L.n_terms, L.n_entries, L.d)
                                  : tree_worst_case(L.depth, L.d);
    v["WORST_PLANES"] = std::to_string(w.plane_tests);
    v["WORST_LAWS"] = std::to_string(w.laws);
    v["WORST_COMPARISONS"] = std::to_string(w.comparisons);
    v["WORST_OPERATIONS"] = std::to_string(w.operations());
    v["PLANES_ROLE"] = L.lattice ? " (the feasible set's facets)" : "";
    char lattice_tol[32];
    std::snprintf(lattice_tol, sizeof lattice_tol, "%.0e", info.lattice_tol);
    v["LATTICE_TOL"] = lattice_tol;
    v["TABLES_DOC"] = render_doc(L.lattice ? "tables_lattice" : "tables_tree", v);
    v["TABLES_CHOICE"] = info.tables_choice.name.empty() ? "" : "\n *\n" + paragraph(info.tables_choice, v);
    v["LOCATION_MACROS"] = render_doc(L.lattice ? "config_lattice" : "config_tree", v);
    v["STATUS_OK"] = std::to_string(EMPCC_STATUS_OK);
    v["STATUS_CLAMPED"] = std::to_string(EMPCC_STATUS_CLAMPED);
    v["STATUS_NO_REGION"] = std::to_string(EMPCC_STATUS_NO_REGION);
    v["STATUS_NONFINITE"] = std::to_string(EMPCC_STATUS_NONFINITE);
    v["STATUS_BAD_TABLE"] = std::to_string(EMPCC_STATUS_BAD_TABLE);
    v["TOLERANCES"] = info.tolerances;
    v["MIRROR"] = std::to_string(info.mirror_axis + 1);
    v["MIRROR_AXIS"] = std::to_string(info.mirror_axis);
    v["SYMMETRY_DOC"] = render_doc(info.mirror_axis < 0 ? "symmetry_none" : "symmetry_odd", v);
    v["FORMULATION"] =
        info.formulation.name.empty() ? render_doc("formulation_own", v) : paragraph(info.formulation, v);
    return v;
}

// The parameters, and the caller's reference paragraph and example statement (ControllerInfo).
void reference_values(Values& v, const ControllerInfo& info, const Layout& L) {
    std::vector<Values> params;
    for (std::size_t i = 0; i < L.d; ++i) {
        const auto k = static_cast<Eigen::Index>(i);
        params.push_back({{"INDEX", std::to_string(i)},
                          {"NAME", c_comment_text(info.parameters.at(i))},
                          {"LO", fmt(info.box.lo(k))},
                          {"HI", fmt(info.box.hi(k))}});
    }
    v["PARAMETERS"] = render_lines("parameter_line", params);
    v["REFERENCE_DOC"] = paragraph(info.reference_doc, v);
    v["EXAMPLE_REFERENCE"] = paragraph(info.example_reference, v);
}

// The header's flash paragraph and the code figures as macros.
void flash_values(Values& v, const Layout& L, const TableBytes& b) {
    v["TABLE_BYTES"] = std::to_string(b.tables());
    v["PLANE_BYTES"] = std::to_string(b.planes);
    v["NODE_BYTES"] = std::to_string(b.nodes);
    v["LAW_BYTES"] = std::to_string(b.laws);
    v["LOCATION_NAME"] = L.lattice ? "terms" : "nodes";
    v["BOX_BYTES"] = std::to_string(b.other);
    v["COMPILER"] = measured_stack_compiler;
    std::vector<Values> targets;
    std::string macros;
    for (const MeasuredCode& m : measured_code) {
        if (m.real != L.real || m.lattice != L.lattice || L.d != measured_stack_n_theta) continue;
        targets.push_back({{"TARGET", m.name},
                           {"CODE_BYTES", std::to_string(m.bytes)},
                           {"TOTAL_BYTES", std::to_string(b.tables() + m.bytes)}});
        macros += "#define " + v.at("GUARD") + "_MPC_CODE_BYTES_" + m.macro + " " + std::to_string(m.bytes) + "\n";
    }
    v["CODE_TARGETS"] = render_lines("code_target_line", targets);
    // the measured targets' lines; "on other targets" then continues their list, indented as it
    v["CODE_LINES"] = targets.empty() ? "" : render_doc("flash_measured", v);
    v["CONTINUED"] = targets.empty() ? "" : "\n *  ";
    v["OTHER_CODE_BYTES"] = std::to_string(code_bytes(L.real, L.d, CodeTarget::Other, L.lattice).bytes);
    v["FLASH"] = render_doc("flash", v);
    v["CODE_MACROS"] = macros.empty() ? "" : render_doc("code_macros", v) + "\n" + macros;
}

// The header's stack paragraph, with the figures as macros for the tables the firmware tests
// measure.
void stack_values(Values& v, const Layout& L) {
    const auto of_real = [&](const MeasuredStack& m) { return m.real == L.real && m.lattice == L.lattice; };
    const bool measured =
        L.d == measured_stack_n_theta && std::any_of(std::begin(measured_stack), std::end(measured_stack), of_real);
    v["EVAL_NAME"] = v.at("PREFIX") + "_mpc_eval";
    v["KIND"] = std::string(L.q31 ? "q31" : "float") + (L.lattice ? " lattice" : "");
    v["MEASURED_N"] = std::to_string(measured_stack_n_theta);
    v["COMPILER"] = measured_stack_compiler;
    std::vector<Values> lines;
    std::string macros;
    for (const MeasuredStack& m : measured_stack) {
        if (measured ? !of_real(m) : m.lattice) continue;
        const std::size_t bytes = static_cast<std::size_t>(m.bytes) + (m.lattice ? 4 * L.n_laws : 0);
        lines.push_back({{"TARGET", m.target},
                         {"FLAGS", m.flags},
                         {"BYTES", std::to_string(bytes)},
                         {"LIBGCC", std::to_string(m.libgcc)},
                         {"STACK_REAL", real_name(m.real)}});
        macros += "#define " + v.at("GUARD") + "_MPC_STACK_BYTES_" + m.macro + " " + std::to_string(bytes) + "\n";
    }
    // measured: the lines are of these tables' number type; otherwise each says its own
    v["STACK_LINES"] = render_lines(measured ? "stack_line" : "stack_line_of_real", lines);
    v["STACK"] = render_doc(measured ? "stack_measured" : "stack_unmeasured", v);
    v["STACK_MACROS"] = measured ? render_doc("stack_macros", v) + "\n" + macros : "";
}

// What a plane test and u0 need to be as written (the header's paragraph after the tables'
// sizes), the runtime's type and entry point, and for q31 the formats.
void exactness_values(Values& v, const Layout& L, const FixedAccuracy& acc, const ControllerInfo& info) {
    const std::string& P = v.at("GUARD");
    v["RUNTIME_TYPE"] = std::string(L.q31 ? "#define EMPCC_Q31 1" : "#define EMPCC_REAL " + v.at("PREFIX") + "_real_t") +
                        (L.lattice ? "\n#define EMPCC_LATTICE " + std::to_string(L.n_laws) + " /* the lattice's laws */" : "");
    v["STRUCT"] = L.q31 ? "empcc_pwa_q31" : "empcc_pwa";
    v["EVAL"] = L.q31 ? "empcc_pwa_q31_eval" : "empcc_pwa_eval";
    v["FIXED_POINT"] = "";
    if (!L.q31) {
        // float tables: how they decide the plane tests float cannot
        v["NEAR_PLANE"] = L.dbl ? "" : render_doc("near_plane_float", v);
        v["EXACTNESS"] = render_doc("exactness_float", v);
        return;
    }
    const auto figure = [](const char* format, double x) {
        char buf[40];
        std::snprintf(buf, sizeof buf, format, x);
        return std::string(buf);
    };
    v["PLANE_ERROR"] = figure("%.1e", acc.plane_error);
    v["LAW_ERROR"] = figure("%.2e", acc.law_error);
    v["LAW_ERROR_REL"] = figure("%.1e", acc.law_error / u_scale(info.u_min, info.u_max));
    v["EXACTNESS"] = render_doc("exactness_q31", v);
    std::string units;
    for (const NamedConstant& c : info.constants)
        units += ", " + c.name + " in those of\n * theta[" + std::to_string(c.q31_theta) + "]";
    v["CONSTANT_UNITS"] = units;
    std::string macros = render_doc("fixed_point_formats", v) + "\n";
    for (std::size_t i = 0; i < L.d; ++i)
        macros += "#define " + P + "_MPC_THETA" + std::to_string(i) + "_FRAC_BITS " +
                  std::to_string(L.fixed.theta_frac[i]) + "\n";
    std::string list;
    for (std::size_t i = 0; i < L.d; ++i) list += (i ? ", " : "") + std::to_string(L.fixed.theta_frac[i]);
    macros += "#define " + P + "_MPC_THETA_FRAC_BITS_LIST " + list + " /* the above, as an initialiser */\n";
    macros += "#define " + P + "_MPC_U_FRAC_BITS " + std::to_string(L.fixed.u_frac) + "\n";
    macros += "#define " + P + "_MPC_Q31_PLANE_ERROR " + exact_text(acc.plane_error) +
              " /* a plane test is exact further from it */\n";
    macros += "#define " + P + "_MPC_Q31_LAW_ERROR " + exact_text(acc.law_error) +
              " /* |u0 - the generator's law, clamped| */\n";
    v["FIXED_POINT"] = macros;
}

}  // namespace emit_detail

CodeTarget parse_target(const std::string& name) {
    for (CodeTarget t : {CodeTarget::CortexM4F, CodeTarget::CortexM0Plus, CodeTarget::Other})
        if (name == target_name(t)) return t;
    throw OptionError("--target " + name + ": must be cortex-m4f, cortex-m0plus or other");
}

const char* target_name(CodeTarget t) {
    switch (t) {
        case CodeTarget::CortexM4F:
            return "cortex-m4f";
        case CodeTarget::CortexM0Plus:
            return "cortex-m0plus";
        case CodeTarget::Other:
            return "other";
    }
    return "?";
}

CodeBytes code_bytes(Real real, std::size_t n_theta, CodeTarget target, bool lattice) {
    for (const MeasuredCode& m : measured_code)
        if (m.real == real && m.lattice == lattice && m.target == target && n_theta == measured_stack_n_theta)
            return {m.bytes, true, std::string(m.name) + " code, bounding empcc's firmware tests' measurement"};
    return {stated_code_bytes, false,
            std::string("code on ") + (target == CodeTarget::Other ? "other targets" : target_name(target)) +
                ", a stated bound (not measured)"};
}

}  // namespace empcc
