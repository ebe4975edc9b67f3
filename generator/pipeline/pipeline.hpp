// The pipeline as one library call: a problem file in, the files of its C controller out.
//
//   load_problem        crane or generic mpQP file -> the mpQP of (12)-(16) in standard form
//   partition_of        the certified explicit solution (engine), or a partition file for it
//   generate_controller alpha (crane), partition, first-move laws, merge, tree, emit
//
// The CLI's generate, simulate, verify and plot are thin layers over these; nothing here
// prints or writes files (GenerateResult::files is written by the caller).
#pragma once
#include "core/problem.hpp"
#include "core/tolerances.hpp"
#include "crane/crane_file.hpp"
#include "emit/emit.hpp"
#include "engine/mpqp.hpp"
#include "lookup/lattice.hpp"
#include "lookup/merge.hpp"
#include "lookup/tree.hpp"

#include <functional>
#include <string>
#include <vector>

namespace empcc {

enum class ProblemKind { Crane, MpQP };

// Looks at the top-level keys: "crane" -> crane file, "H" -> generic mpQP file.
ProblemKind detect_problem_kind(const std::string& path);

// The problem behind a file, in mpQP form; crane is filled for crane files only.
struct LoadedProblem {
    std::string path;
    ProblemKind kind = ProblemKind::MpQP;
    CraneProblem crane;
    MpQP mpqp;  // theta as the controller takes it (w1 included)
    ReferenceLevels levels;  // active for mpc.reference = "operator": one problem per value
    bool is_crane() const { return kind == ProblemKind::Crane; }
};

// InputError naming the field for a bad file, or "H: must be positive definite".
LoadedProblem load_problem(const std::string& path);

// The loaded problem of a crane formulation (path: the file it is named after). InputError
// when mpc.reference = "operator" and the w1 box does not hold +-alpha.
LoadedProblem crane_problem(const std::string& path, const CraneProblem& pb);

// The coordinate of theta that is the reference w1 (crane files), or -1 (generic mpQP files).
int reference_index(const LoadedProblem& problem);

// The mpQP of the part of problem's box answered by value i of its levels: w1 fixed there
// (fix_parameter), the other parameters free.
MpQP level_problem(const LoadedProblem& problem, std::size_t i);

// Called from time to time during a solve with (regions, frontier, elapsed seconds).
using SolveProgress = std::function<void(std::size_t, std::size_t, double)>;

struct PartitionOptions {
    std::string file;  // a partition file (empcc solve -o) to read instead of solving; "" solves
    int threads = 2;
    SolveProgress progress;
    Tolerances tol;  // the policy; a partition file must have been computed with the same engine values
    double time_limit = 0;  // seconds of exploration before the solve stops (LimitReached); 0: none
    // Stop (TablesTooLarge) once the regions found carry more distinct first-move laws than
    // this; 0: none. generate_controller sets it from GenerateOptions::max_table_bytes.
    std::size_t max_laws = 0;
};

// The certified partition of problem (NumericalError if the certificate fails, LimitReached
// at the time limit), or the one in options.file (InputError unless it was computed for this
// very problem with the same engine tolerances and passes recheck_partition). With levels,
// the partitions of the level problems, each certified, lifted to theta (lift_levels); no
// partition file then.
Partition partition_of(const LoadedProblem& problem, const PartitionOptions& options);

// How the tables store the first-move law (generate --tables): a point-location tree, a
// lattice (lookup/lattice.hpp; exact on the feasible set, no tree), or the one of the two with
// the smaller flash within GenerateOptions::max_operations.
enum class Tables { Tree, Lattice, Auto };
Tables parse_tables(const std::string& name);  // OptionError naming --tables
const char* tables_name(Tables t);  // "tree", "lattice", "auto"

struct GenerateOptions {
    PartitionOptions partition;  // its tol is the policy of every stage
    std::string prefix = "crane";
    Real real = Real::Float;
    CodeTarget target = CodeTarget::CortexM4F;  // whose code the flash figure counts
    DocParagraph formulation;  // ControllerInfo::formulation: set when problem is a reduced one
    std::string formulation_hash;  // ControllerInfo::formulation_hash: its crane file's FNV-1a 64
    std::string formulation_file;  // ControllerInfo::formulation_file: that file's name
    // Stop (TablesTooLarge) before merging when the first-move laws alone need more table bytes
    // than this (min_table_bytes); 0: no limit.
    std::size_t max_table_bytes = 0;
    Tables tables = Tables::Auto;
    // The most operations per call (WorstCase::operations) the tables may take; 0: no limit.
    // Auto chooses among the representations within it; LimitReached when none is.
    std::size_t max_operations = 0;
    // The flash the controller must fit (tables and code, bytes; 0: none): auto then takes,
    // of the representations within max_operations that fit, the one with the fewest
    // operations (a budget's search sizes its candidates so); without a budget the smaller.
    std::size_t flash_budget = 0;
    // Store half the tables when the problem is exactly odd (is_odd, lookup/symmetry.hpp); the
    // runtime mirrors the other half.
    bool symmetry = true;
    // Called as each stage after the solve starts, with a line saying what it does (may be
    // empty): merging and the tree take minutes on sliver-rich partitions.
    std::function<void(const std::string&)> stage;
    // The partition of problem already solved and certified, or read and re-checked
    // (partition_of): used instead of solving again. Not for a problem with reference levels.
    const Partition* solved = nullptr;
};

// The controller's description for emit (built from the problem: for a crane its limits, Ts,
// the jog reference ALPHA and its dx_max -> alpha map), and the crane's alpha for reports.
struct GeneratedInfo : ControllerInfo {
    bool jog = false;  // theta's last entry is the jog reference w1 (crane)
    double alpha = 0, dx_max = 0;
    std::string alpha_warning;  // AlphaResult::warning
};

struct GenerateResult {
    GeneratedInfo info;
    Partition partition;
    double solve_seconds = 0;  // solving (or reading) the partition
    FirstMovePartition first_move;  // regions with their first-move laws, unmerged (the half
        // theta_j >= 0 when info.mirror_axis = j >= 0)
    FirstMovePartition merged;
    MergeStats merge;
    std::size_t infeasible_pieces = 0;  // pieces of the box without a law (infeasible QP)
    TreeOptions tree_options;  // as used (the tolerance policy's agree_tol, thin_tol)
    PointLocationTree tree;
    TreeStats tree_stats;
    // The lattice (when built: Tables::Lattice or Auto, no reference levels), over merged's laws,
    // valid on the feasible set its facets bound; why none was built or it was refused.
    bool lattice_built = false;
    LatticePWA lattice;
    LatticeStats lattice_stats;
    LatticeCheck lattice_check;
    std::vector<Hyperplane> facets;
    std::string lattice_refused;
    // What each representation takes (the lattice's when built), and which the files hold.
    TableBytes tree_bytes, lattice_bytes;
    WorstCase tree_worst, lattice_worst;
    bool emitted_lattice = false;
    TableBytes bytes;  // the emitted one's
    std::vector<GeneratedFile> files;  // to be written with write_files
};

// The files of r's controller with other emit options (a caller's prefix or header
// paragraphs), in the representation r chose; its bytes.
std::vector<GeneratedFile> emit_generated(const GenerateResult& r, const EmitOptions& options, TableBytes* bytes);

// The largest |u0| the first-move laws reach over the box: a generic mpQP's force range.
double first_move_bound(const FirstMovePartition& first_move, const ParamBox& box);

// The whole pipeline. InputError for a bad option, NumericalError from a failing stage.
GenerateResult generate_controller(const LoadedProblem& problem, const GenerateOptions& options);

}  // namespace empcc
