// The generated C controller: templates/ filled with the tree's or the lattice's tables, plus the hand-written
// runtime_c/ evaluator it includes. Numbers are written so they read back exactly (%.9g for
// float, %.17g for double); NaN or Inf in a table is a generation error. Same input, same
// bytes: no timestamps, tables in the tree's (deterministic) order.
#pragma once
#include "core/files.hpp"
#include "lookup/lattice.hpp"
#include "lookup/tree.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace empcc {

// A constant of the problem that the config header carries as <PREFIX>_MPC_<name>, in the
// tables' number type (q31: in the format of theta[q31_theta]), with its comment.
struct NamedConstant {
    std::string name;  // upper case: <PREFIX>_MPC_<name>
    double value = 0;
    std::size_t q31_theta = 0;
    std::string comment;
};

// A paragraph of the header that the caller describes (its problem's, which emit does not
// know): templates/doc/<name>.in filled with values and the header's own (GUARD, INPUT_NAME,
// FORMULATION_HASH, ... : the names from input files escaped where emit takes them in); a value
// may not reuse one of the header's keys. wrap: its lines rewrapped (wrap_comment, render.hpp).
// An empty name: no paragraph.
struct DocParagraph {
    DocParagraph() = default;
    DocParagraph(std::string name_, std::map<std::string, std::string> values_ = {}, bool wrap_ = false)
        : name(std::move(name_)), values(std::move(values_)), wrap(wrap_) {}
    std::string name;
    std::map<std::string, std::string> values;
    bool wrap = false;
};

// What the header documents and the runtime needs besides the tables. The caller describes its
// problem (constants, reference lines); emit knows only an mpQP's controller.
struct ControllerInfo {
    std::vector<std::string> parameters;  // one line per theta entry: name, unit
    ParamBox box;
    double Ts = 0, u_min = 0, u_max = 0;
    double u_safe = 0;  // returned for NaN/Inf theta and outside the feasible set
    std::vector<NamedConstant> constants;  // after U_SAFE in the config header
    // The header's paragraph on theta's reference, and the example's statement setting it
    // (example_main.c: `button` is the operator's input).
    DocParagraph reference_doc, example_reference;
    std::string box_source;  // what the input file calls the box, for messages
    int mirror_axis = -1;  // j >= 0: the tables cover theta_j >= 0 and u0 is odd
    std::size_t regions = 0, merged_regions = 0;
    std::string input_name, input_hash;  // file name and FNV-1a 64 of its bytes (hex)
    std::string tolerances;  // the policy it was built with, describe() lines
    // Key values of that policy, as <PREFIX>_MPC_<name> macros of the config header: (name,
    // value relative to max(|u_min|, |u_max|)).
    std::vector<std::pair<std::string, double>> tolerance_facts;
    // The header's paragraph when the tables solve a reduced formulation of the input file
    // (empcc explore): what differs and how closely it behaves like the full MPC; no name: its own.
    DocParagraph formulation;
    std::string formulation_hash;  // FNV-1a 64 of that formulation's problem file; "" : its own
    std::string formulation_file;  // that file's name in the controller's directory; "" : its own
    // The header's sentence on why the tables are a tree or a lattice (generate --tables); no
    // name: none.
    DocParagraph tables_choice;
    // A lattice's terms are certified below the first move within this, relative to u_scale.
    double lattice_tol = 0;
    // generate's --tables and --max-operations as given (the config header's facts, for
    // verify's regeneration).
    std::string tables_option = "tree";
    std::size_t max_operations = 0;
    std::size_t flash_budget = 0;  // GenerateOptions::flash_budget, which auto's choice saw
};

// The number type of the tables and the API (generate --real): float, double, or q31, fixed
// point in int32_t for cores without an FPU (FixedFormat).
enum class Real { Float, Double, Q31 };
Real parse_real(const std::string& name);  // OptionError naming --real
const char* real_name(Real r);  // "float", "double", "q31"

// The target whose flash a controller's code is counted for (generate --target): the firmware
// tests measure the Cortex-M ones; for any other a stated bound applies.
enum class CodeTarget { CortexM4F, CortexM0Plus, Other };
CodeTarget parse_target(const std::string& name);  // OptionError naming --target
const char* target_name(CodeTarget t);  // "cortex-m4f", "cortex-m0plus", "other"

// The flash the code of a controller takes on a target: the runtime's .text (empcc_pwa.h and
// <prefix>_mpc.c) and the libgcc routines it calls, as the firmware tests measure it
// (targets/run_firmware.sh fails when a measurement exceeds it), or a stated bound where
// nothing is measured.
struct CodeBytes {
    std::size_t bytes = 0;
    bool measured = false;  // a bound on a firmware test's measurement; false: stated
    std::string basis;  // what the figure is
};
CodeBytes code_bytes(Real real, std::size_t n_theta, CodeTarget target, bool lattice = false);

struct EmitOptions {
    std::string prefix;  // a C identifier (check_prefix): every symbol and file name starts with it
    Real real = Real::Float;
    CodeTarget target = CodeTarget::CortexM4F;  // whose code figure TableBytes::code holds
};

// Flash of the tables (the sizes the emitted arrays have) and of the code on the target.
struct TableBytes {
    std::size_t planes = 0, nodes = 0, laws = 0, other = 0;
    std::size_t code = 0;  // code_bytes(...).bytes for EmitOptions::target
    std::size_t index_bytes = 2;  // of a tree index: 2 (16-bit) or 4 (32-bit), as the layout chose
    std::size_t tables() const { return planes + nodes + laws + other; }
    std::size_t total() const { return tables() + code; }  // what a flash budget holds
};

// The files of the controller: <prefix>_mpc.h, <prefix>_mpc.c, <prefix>_mpc_config.h,
// empcc_pwa.h (runtime_c), example_main.c, CMakeLists.txt. InputError for a bad prefix,
// NumericalError naming the table and entry for a non-finite number.
std::vector<GeneratedFile> emit_controller(const PointLocationTree& tree, const FirstMovePartition& laws,
                                           const ControllerInfo& info, const EmitOptions& options,
                                           TableBytes* bytes = nullptr, struct FixedAccuracy* accuracy = nullptr);

// The same controller with the first-move law as a lattice (lookup/lattice.hpp) over the laws
// of fm its terms use, valid on the feasible set that facets bound (unit normals, a theta <= b
// inside): no tree. The laws are stored in fm's order, only those the terms use.
std::vector<GeneratedFile> emit_lattice_controller(const LatticePWA& lattice, const std::vector<Hyperplane>& facets,
                                                   const FirstMovePartition& fm, const ControllerInfo& info,
                                                   const EmitOptions& options, TableBytes* bytes = nullptr,
                                                   struct FixedAccuracy* accuracy = nullptr);

// A lower bound on the tables of any controller with this many first-move laws over d
// parameters: a row per law and a tree of at least laws - 1 nodes (16-bit indices), planes
// not counted; lattice: the lattice's bound instead, every law in a term (a lattice that
// leaves a law out, one whose regions are all slivers, stores fewer). Lets a caller give up
// on a partition before merging and building its tree.
std::size_t min_table_bytes(std::size_t laws, std::size_t d, Real real, bool lattice = false);

// A bound on |fl(a theta - b) - (a theta - b)| over the box (the runtime clamps theta into
// it) for every plane, evaluated in float with a and b rounded to float, rounded up to a
// float: the float tables' plane_tol (float tests closer than it are redone on planes +
// residues, see PlaneResidues).
double float_test_tolerance(const std::vector<Hyperplane>& planes, const ParamBox& box);
// The bound per unit of |a| |theta| + |b| at one theta (the runtime's plane_err): plane_tol is
// it times the largest over the box and the planes.
float float_test_factor(std::size_t n_theta);

// The float tables' plane residues: per plane entry (a, then b) the rounding residue
// x - (float)x as q * scale, q a 16-bit integer, scale a power of two chosen so the largest
// residue fills 15 bits. planes + q * scale is the generator's plane within `error` (|a theta -
// b| over the box), far below the 1e-8 the tree keeps between a plane and what it separates.
struct PlaneResidues {
    std::vector<std::int16_t> q;
    double scale = 1;
    double error = 0;
};
PlaneResidues plane_residues(const std::vector<Hyperplane>& planes, const ParamBox& box);

// The q31 formats: theta_i = x_i 2^-theta_frac[i] with |x_i| < 2^29 over the box (fewer bits
// beyond 6 parameters: empcc_pwa.h's 32-bit sums), u0 = y 2^-u_frac with |y| < 2^30 for every u
// in [-u_scale, u_scale].
struct FixedFormat {
    std::vector<int> theta_frac;
    int u_frac = 0;
};
FixedFormat fixed_format(const ParamBox& box, double u_scale);

// The q31 planes (struct empcc_pwa_q31) of a theta <= b: alpha x <= b with alpha_i = a_i 2^-f_i,
// scaled by the largest 2^E that keeps sum |alpha_i| 2^E below 2^29 and |b| 2^E below 2^60,
// rounded half up to integers A (as hi, lo pairs: A_i = hi 2^16 + lo, lo in [-2^15, 2^15)) and
// B, and the rounding residues' next 16 bits (A's, then B's). error bounds the second stage of
// the runtime's test in a theta - b over the box: (sum |x_i| + 1) 2^-16 2^-E, each residue
// being within one unit of 2^-16 (half a unit, or one where 2^15 is clipped).
struct FixedPlanes {
    std::vector<std::int16_t> a, residues;
    std::vector<std::int64_t> b;
    double error = 0;
};
FixedPlanes fixed_planes(const std::vector<Hyperplane>& planes, const ParamBox& box, const FixedFormat& f);

// The q31 tables' accuracy, stated in the header: a plane test is exact wherever theta lies
// further than plane_error (in a theta - b, unit normals) from the generator's plane, and a
// returned u0 is within law_error of the double law (clamped into [u_min, u_max]) at the same
// theta. Both are bounds over the box, computed from the rounded tables.
struct FixedAccuracy {
    double plane_error = 0, law_error = 0;
};

// InputError unless prefix is a C identifier of at most 24 characters.
void check_prefix(const std::string& prefix);
// A C literal that reads back as exactly the stored value: the float nearest v (%.9g, 'f')
// or v itself (%.17g). NaN, Inf and floats out of range are generation errors (NumericalError
// naming what).
std::string real_literal(double v, bool dbl, const std::string& what);

// A controller's files, all or nothing: the old manifest and any leftover temporaries are
// removed first, the files written (write_files), and the manifest (controller_manifest: each
// file's FNV-1a 64 and name) last. A run stopped in between leaves no manifest, and a
// directory without one, or whose files differ from it, is refused where controllers are
// loaded (NativeController::load).
void write_controller(const std::string& dir, const std::vector<GeneratedFile>& files);
extern const char* const controller_manifest;  // "empcc_manifest.txt"

// FNV-1a 64 of a file's bytes as 16 hex digits (text_hash, core/hash.hpp, of its contents).
std::string file_hash(const std::string& path);

// Version string written into generated files.
extern const char* const generator_version;

}  // namespace empcc
