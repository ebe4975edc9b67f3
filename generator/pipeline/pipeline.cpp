#include "pipeline/pipeline.hpp"

#include "core/error.hpp"
#include "core/json_input.hpp"
#include "core/sampling.hpp"
#include "crane/alpha.hpp"
#include "crane/qp.hpp"
#include "crane/sim.hpp"
#include "emit/render.hpp"
#include "engine/coverage_certificate.hpp"
#include "engine/sampled_check.hpp"
#include "engine/partition_io.hpp"
#include "lookup/merge.hpp"
#include "lookup/symmetry.hpp"
#include "pipeline/levels.hpp"
#include "reference/reference_qp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

namespace empcc {

ProblemKind detect_problem_kind(const std::string& path) {
    const nlohmann::json root = parse_json(read_file(path), path);
    if (root.is_object() && root.contains("crane")) return ProblemKind::Crane;
    if (root.is_object() && root.contains("H")) return ProblemKind::MpQP;
    throw InputError(path + ": neither a crane file (no \"crane\") nor an mpQP file (no \"H\")");
}

LoadedProblem load_problem(const std::string& path) {
    LoadedProblem lp;
    lp.path = path;
    lp.kind = detect_problem_kind(path);
    if (lp.kind == ProblemKind::Crane) {
        lp = crane_problem(path, load_crane_problem(path));
    } else {
        lp.mpqp = load_mpqp(path);
        if (Eigen::LLT<Eigen::MatrixXd>(lp.mpqp.H).info() != Eigen::Success)
            throw InputError(path + ": H: the QP Hessian is not positive definite");
        check_solvable(lp.mpqp, path);
    }
    return lp;
}

LoadedProblem crane_problem(const std::string& path, const CraneProblem& pb) {
    LoadedProblem lp;
    lp.path = path;
    lp.kind = ProblemKind::Crane;
    lp.crane = pb;
    lp.mpqp = to_mpqp(build_crane_qp(pb), pb.domain);
    check_solvable(lp.mpqp, pb.source, "mpc.lambda2, mpc.lambda_u (the weights of the QP Hessian)");
    if (pb.mpc.reference == ReferenceHandling::Operator) {
        const double alpha = solve_alpha(release_problem(pb), pb.dx_max).alpha;
        lp.levels.index = crane_reference_index;
        lp.levels.values = {-alpha, 0.0, alpha};
        const double lo = pb.domain.lo(3), hi = pb.domain.hi(3);
        if (!(lo < -alpha && alpha < hi)) {
            char what[200];
            std::snprintf(what, sizeof what,
                          ": domain.w1 = [%.6g, %.6g] must hold -alpha and alpha = %.6g inside "
                          "(mpc.reference = \"operator\")",
                          lo, hi, alpha);
            throw InputError(pb.source + what);
        }
    }
    return lp;
}

int reference_index(const LoadedProblem& problem) { return problem.is_crane() ? crane_reference_index : -1; }

MpQP level_problem(const LoadedProblem& problem, std::size_t i) {
    return fix_parameter(problem.mpqp, problem.levels.index, problem.levels.values[i]);
}

namespace {

bool same_problem(const MpQP& a, const MpQP& b) {
    return a.H == b.H && a.F == b.F && a.f == b.f && a.A == b.A && a.b == b.b && a.S == b.S &&
           a.theta_box.lo == b.theta_box.lo && a.theta_box.hi == b.theta_box.hi;
}

// %.9g, as the header writes its figures.
std::string figure(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

// The constant ALPHA every controller carries (the sandbox's runner reads it): the crane's jog
// reference, 0 for a generic mpQP.
NamedConstant alpha_constant(double alpha, std::size_t n_theta) {
    return {"ALPHA", alpha, n_theta - 1, "w1 while the jog button is pressed (0 released)"};
}

// The header's jog paragraph: alpha for dx_max, the dx_max -> alpha map of (19) to interpolate
// for another, and solve_alpha's warning.
DocParagraph jog_doc(const ReleaseProblem& rp, const GeneratedInfo& info) {
    std::vector<std::map<std::string, std::string>> map;
    for (const AlphaTableEntry& e : alpha_table(rp, 10))
        map.push_back({{"DX_MAX", figure(e.dx_max)}, {"ALPHA", figure(e.alpha)}});
    const std::string warning =
        info.alpha_warning.empty() ? "" : render_doc("alpha_warning", {{"WARNING", info.alpha_warning}});
    return {"reference_jog",
            {{"ALPHA", figure(info.alpha)},
             {"DX_MAX", figure(info.dx_max)},
             {"ALPHA_MAP", render_lines("alpha_map_line", map)},
             {"ALPHA_WARNING", warning}}};
}

// What the header documents and the runtime needs besides the tables: for a crane, its
// limits, Ts and alpha with the dx_max -> alpha map of (19).
GeneratedInfo controller_info(const LoadedProblem& problem) {
    GeneratedInfo info;
    info.box = problem.mpqp.theta_box;
    info.input_name = std::filesystem::path(problem.path).filename().string();
    info.input_hash = file_hash(problem.path);
    const std::size_t d = static_cast<std::size_t>(info.box.lo.size());
    if (!problem.is_crane()) {
        info.parameters = problem.mpqp.theta_box.names;
        info.constants = {alpha_constant(0, d)};
        info.reference_doc = {"reference_mpqp"};
        info.example_reference = {"example_mpqp"};
        info.box_source = "theta_min, theta_max";
        return info;
    }
    const CraneProblem& pb = problem.crane;
    info.parameters = {"cart velocity [m/s]", "sway angle [rad]", "sway rate [rad/s]",
                       "w1, payload velocity reference [m/s]"};
    if (problem.levels.active())
        info.parameters.back() = render_doc("parameter_levels", {{"NAME", info.parameters.back()},
                                                                 {"LOW", figure(problem.levels.values.front())},
                                                                 {"HIGH", figure(problem.levels.values.back())}});
    info.Ts = pb.mpc.Ts;
    info.u_min = pb.limits.u_min;
    info.u_max = pb.limits.u_max;
    info.dx_max = pb.dx_max;
    info.jog = true;
    const ReleaseProblem rp = release_problem(pb);
    const AlphaResult alpha = solve_alpha(rp, pb.dx_max);
    info.alpha = alpha.alpha;
    info.alpha_warning = alpha.warning;
    info.constants = {alpha_constant(info.alpha, d)};
    info.reference_doc = jog_doc(rp, info);
    info.example_reference = {"example_jog", {{"REFERENCE_INDEX", std::to_string(d - 1)}}};
    info.box_source = "domain";
    return info;
}

// The tree's tolerances in u0 units: the policy's, relative to the force range.
// q31 tables serve at the float tables' tolerance (their error is far below it).
TreeOptions tree_options(const ControllerInfo& info, const Tolerances& tol, bool real_double, int threads) {
    TreeOptions to;
    to.tol = tol;
    to.u_min = info.u_min;
    to.u_max = info.u_max;
    const double scale = u_scale(info.u_min, info.u_max);
    to.agree_tol = tol.agree * scale;
    to.thin_tol = tol.thin(real_double) * scale;
    to.threads = threads;
    return to;
}

}  // namespace

namespace {

// Counts the distinct first-move laws of the regions as the exploration finds them (called
// under its lock), on the law_key grid relative to the first region's largest entry: 1000 times
// coarser than the law identity the tables use (unless the laws grow 1000-fold), so it rather
// counts too few.
class LawCounter {
  public:
    explicit LawCounter(std::size_t max_laws) : max_(max_laws) {}
    bool operator()(const CriticalRegion& r, double law_key_tol) {
        if (scale_ == 0) scale_ = std::max({1.0, std::abs(r.k0), r.K0.cwiseAbs().maxCoeff()});
        keys_.insert(law_key(r.K0, r.k0, law_key_tol * scale_));
        return tripped_ = keys_.size() > max_;
    }
    bool tripped() const { return tripped_; }
    std::size_t count() const { return keys_.size(); }

  private:
    std::size_t max_;
    double scale_ = 0;
    std::set<std::vector<long long>> keys_;
    bool tripped_ = false;
};

// The certified partition of one mpQP; what stops it is named after `what`.
Partition solve_one(const MpQP& qp, const std::string& what, const PartitionOptions& opt, double time_limit) {
    MpqpOptions mo;
    mo.threads = opt.threads;
    mo.progress = opt.progress;
    mo.tol = opt.tol;
    mo.time_limit = time_limit;
    LawCounter laws(opt.max_laws);
    if (opt.max_laws > 0) mo.stop = [&](const CriticalRegion& r) { return laws(r, opt.tol.law_key); };
    CertifiedPartition cp = solve_certified(qp, reference_oracle(), mo);
    if (laws.tripped())
        throw TablesTooLarge("its solve stopped when its regions carried " + std::to_string(laws.count()) +
                             " first-move laws, over the " + std::to_string(opt.max_laws) +
                             " the table-byte limit allows");
    if (cp.partition.frontier > 0) {
        char limit[32];
        std::snprintf(limit, sizeof limit, "%g", opt.time_limit);
        // No counts: where the limit strikes depends on the machine and the threads' timing, and
        // the text reaches a header, which the same input must reproduce byte for byte.
        throw LimitReached("its solve stopped at the time limit of " + std::string(limit) + " s");
    }
    if (!certified(cp))
        throw NumericalError("solve: the partition of " + what +
                             " did not pass its certificate (run empcc solve for details)");
    return std::move(cp.partition);
}

// The partitions of the level problems, in the order of the values, sharing the time limit.
std::vector<Partition> solve_levels(const LoadedProblem& problem, const PartitionOptions& opt,
                                    const std::function<void(const std::string&)>& stage) {
    if (!opt.file.empty())
        throw OptionError("--partition " + opt.file + ": " + problem.path + " has mpc.reference = \"operator\"; its " +
                          std::to_string(problem.levels.values.size()) +
                          " problems (one per w1 value) are solved here");
    std::vector<Partition> parts;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < problem.levels.values.size(); ++i) {
        char what[96];
        std::snprintf(what, sizeof what, "w1 = %.6g (%zu of %zu)", problem.levels.values[i], i + 1,
                      problem.levels.values.size());
        if (stage) stage(std::string("solving the problem at ") + what);
        const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double left = opt.time_limit > 0 ? std::max(1e-3, opt.time_limit - spent) : 0;
        parts.push_back(solve_one(level_problem(problem, i), problem.path + " at " + what, opt, left));
    }
    return parts;
}

// Random parameters a partition file is re-checked at: enough to meet a missing or misplaced
// region of a few per cent of the box, in well under a second on the blocked crane problems.
constexpr std::size_t partition_recheck_samples = 2000;

}  // namespace

Partition partition_of(const LoadedProblem& problem, const PartitionOptions& opt) {
    if (problem.levels.active())
        return lift_levels(solve_levels(problem, opt, {}), problem.levels, problem.mpqp.theta_box);
    if (!opt.file.empty()) {
        PartitionFile pf = read_partition(opt.file);
        if (!same_problem(pf.qp, problem.mpqp))
            throw InputError("--partition " + opt.file + ": computed for another problem than " + problem.path);
        if (!same_engine_tolerances(pf.partition.tolerances, opt.tol))
            throw InputError("--partition " + opt.file + ": computed with other tolerances than this run's:\n" +
                             describe(pf.partition.tolerances, "  "));
        recheck_partition(pf.qp, reference_oracle(), pf.partition, partition_recheck_samples, opt.threads,
                          "--partition " + opt.file);
        return std::move(pf.partition);
    }
    return solve_one(problem.mpqp, problem.path, opt, opt.time_limit);
}

double first_move_bound(const FirstMovePartition& fm, const ParamBox& box) {
    double bound = 0;
    for (const FirstMoveLaw& l : fm.laws)
        bound = std::max(
            bound,
            std::abs(l.k0) +
                (l.K0.cwiseAbs().array() * box.lo.cwiseAbs().cwiseMax(box.hi.cwiseAbs()).transpose().array()).sum());
    return bound;
}

namespace {

// The solve's stop for max_table_bytes (PartitionOptions::max_laws): past this many first-move
// laws the tables cannot fit. Symmetry keeps at least half of them (a law or its mirror twin);
// the margin covers LawCounter's coarser grid, which may split a law at a cell's edge.
std::size_t law_cap(const LoadedProblem& problem, const GenerateOptions& opt) {
    if (opt.max_table_bytes == 0 || opt.solved) return 0;
    const std::size_t d = static_cast<std::size_t>(problem.mpqp.theta_box.lo.size());
    std::size_t fit = 0;  // the most laws whose lower bound still fits
    for (std::size_t step = std::size_t{1} << 40; step > 0; step /= 2)
        if (min_table_bytes(fit + step, d, opt.real, opt.tables != Tables::Tree) <= opt.max_table_bytes) fit += step;
    const bool halved = opt.symmetry && is_odd(problem.mpqp);
    constexpr double margin = 1.25;
    return static_cast<std::size_t>(std::ceil(margin * static_cast<double>((halved ? 2 : 1) * fit + 1)));
}

}  // namespace

Tables parse_tables(const std::string& name) {
    for (Tables t : {Tables::Tree, Tables::Lattice, Tables::Auto})
        if (name == tables_name(t)) return t;
    throw OptionError("--tables = " + name + ": must be tree, lattice or auto");
}

const char* tables_name(Tables t) { return t == Tables::Tree ? "tree" : t == Tables::Lattice ? "lattice" : "auto"; }

namespace {

// Points where a lattice is checked besides every region's centre and facet centres.
constexpr std::size_t lattice_check_samples = 2000;

// The lattice over r.merged's laws (GenerateResult::lattice): built, certified term by term, and
// checked against every region's law at its centre, facet centres and random points, within
// verify's double tolerance; r.lattice_refused says why not.
void build_lattice_tables(const LoadedProblem& problem, const GenerateOptions& opt, GenerateResult& r) {
    if (problem.levels.active()) {
        r.lattice_refused = "the first move of reference levels jumps between levels (a lattice needs a continuous law)";
        return;
    }
    const Tolerances& tol = opt.partition.tol;
    const double us = u_scale(r.info.u_min, r.info.u_max);
    if (opt.stage)
        opt.stage("building the lattice over " + std::to_string(r.merged.laws.size()) + " laws and " +
                  std::to_string(r.merged.regions.size()) + " regions");
    const Halfspaces K = feasible_set_facets(problem.mpqp, r.partition, opt.partition.threads);
    r.facets.clear();
    for (Eigen::Index i = 0; i < K.G.rows(); ++i) r.facets.push_back({K.G.row(i), K.w(i)});
    LatticeOptions lo;
    lo.threads = opt.partition.threads;
    lo.thin_radius = tol.keep_radius;  // as the tree: thinner parts are served by continuity
    // a term may exceed the first move by verify's double tolerance, no more (the header says so)
    r.info.lattice_tol = tol.verify_double;
    lo.cert_tol = tol.verify_double * us;
    try {
        r.lattice = build_lattice(r.merged, lo, &r.lattice_stats);
    } catch (const NumericalError& e) {  // an LP failed, or a region no term serves: the tree stays
        r.lattice_refused = e.what();
        return;
    }
    if (r.lattice_stats.uncertified > 0) {
        char why[160];
        std::snprintf(why, sizeof why, "%zu of its terms could not be certified below the first move (gap up to %.3g)",
                      r.lattice_stats.uncertified, r.lattice_stats.worst_gap);
        r.lattice_refused = why;
        return;
    }
    r.lattice_check = check_lattice(r.lattice, r.merged, tol.verify_double * us, lattice_check_samples,
                                    seeds::lattice_check, tol.keep_radius);
    if (r.lattice_check.failures > 0) {
        char why[160];
        std::snprintf(why, sizeof why, "it differs from the regions' laws at %zu of %zu points (up to %.3g)",
                      r.lattice_check.failures, r.lattice_check.points, r.lattice_check.max_error);
        r.lattice_refused = why;
        return;
    }
    r.lattice_built = true;
}

std::string figures(const TableBytes& b, const WorstCase& w) {
    return std::to_string(b.total()) + " bytes (tables " + std::to_string(b.tables()) + "), " +
           std::to_string(w.operations()) + " operations per call";
}

// Which representation the files hold (opt.tables; auto: of those within opt.max_operations, the
// one with fewer operations where both fit opt.flash_budget, else the smaller flash, the tree on
// a tie), and the header's sentence saying so.
bool choose_lattice(const GenerateOptions& opt, GenerateResult& r) {
    const std::size_t limit = opt.max_operations;
    const auto within = [&](const WorstCase& w) { return limit == 0 || w.operations() <= limit; };
    const std::string lattice_figures =
        r.lattice_built ? figures(r.lattice_bytes, r.lattice_worst) : "not built: " + r.lattice_refused;
    const std::string tree_figures = opt.tables == Tables::Lattice ? "not built" : figures(r.tree_bytes, r.tree_worst);
    bool lattice = false;
    if (opt.tables == Tables::Lattice) {
        if (!r.lattice_built) throw NumericalError("generate --tables lattice: no lattice, " + r.lattice_refused);
        lattice = true;
    } else if (opt.tables == Tables::Auto && r.lattice_built) {
        const bool tree_ok = within(r.tree_worst), lattice_ok = within(r.lattice_worst);
        if (!tree_ok || !lattice_ok)
            lattice = lattice_ok;
        else if (opt.flash_budget > 0 && r.tree_bytes.total() <= opt.flash_budget)  // both fit: the faster
            lattice = r.lattice_worst.operations() < r.tree_worst.operations();
        else
            lattice = r.lattice_bytes.total() < r.tree_bytes.total();
    }
    const WorstCase& w = lattice ? r.lattice_worst : r.tree_worst;
    if (!within(w))
        throw LimitReached("generate --max-operations " + std::to_string(limit) + ": no representation within it (tree: " +
                           tree_figures + "; lattice: " + lattice_figures + ")");
    r.info.tables_choice = DocParagraph(
        "tables_choice",
        {{"CHOICE_KIND", lattice ? "lattice" : "tree"},
         {"CHOICE_OPTION", tables_name(opt.tables)},
         {"CHOICE_LIMIT", (limit == 0 ? std::string() : ", at most " + std::to_string(limit) + " operations") +
                              (r.info.flash_budget == 0 ? std::string()
                                                     : ", within " + std::to_string(opt.flash_budget) +
                                                           " bytes of flash: the fewer operations where both fit")},
         {"CHOICE_TREE", tree_figures},
         {"CHOICE_LATTICE", lattice_figures}},
        true);
    return lattice;
}

}  // namespace

std::vector<GeneratedFile> emit_generated(const GenerateResult& r, const EmitOptions& eo, TableBytes* bytes) {
    return r.emitted_lattice ? emit_lattice_controller(r.lattice, r.facets, r.merged, r.info, eo, bytes)
                             : emit_controller(r.tree, r.merged, r.info, eo, bytes);
}

GenerateResult generate_controller(const LoadedProblem& problem, const GenerateOptions& opt) {
    check_prefix(opt.prefix);
    if (opt.partition.threads < 1)
        throw OptionError("--threads = " + std::to_string(opt.partition.threads) + ": must be >= 1");
    GenerateResult r;
    r.info = controller_info(problem);
    r.info.tolerances = describe(opt.partition.tol, " *   ");
    const bool real_double = opt.real == Real::Double;  // q31 tables serve at the float tolerances
    r.info.tolerance_facts = {{"TOL_AGREE", opt.partition.tol.agree},
                              {"TOL_THIN", opt.partition.tol.thin(real_double)},
                              {"TOL_VERIFY", opt.partition.tol.verify(real_double)}};
    r.info.formulation = opt.formulation;
    r.info.tables_option = tables_name(opt.tables);
    r.info.max_operations = opt.max_operations;
    r.info.flash_budget = opt.tables == Tables::Auto ? opt.flash_budget : 0;  // what the choice saw
    r.info.formulation_hash = opt.formulation_hash;
    r.info.formulation_file = opt.formulation_file;
    const auto t0 = std::chrono::steady_clock::now();
    PartitionOptions po = opt.partition;
    po.max_laws = law_cap(problem, opt);
    if (problem.levels.active()) {
        const std::vector<Partition> parts = solve_levels(problem, po, opt.stage);
        std::vector<FirstMovePartition> fms;
        for (std::size_t i = 0; i < parts.size(); ++i)
            fms.push_back(
                first_move_partition(parts[i], level_problem(problem, i), opt.partition.tol, opt.partition.threads));
        r.partition = lift_levels(parts, problem.levels, problem.mpqp.theta_box);
        r.first_move = lift_levels(fms, problem.levels, problem.mpqp.theta_box);
    } else {
        r.partition = opt.solved ? *opt.solved : partition_of(problem, po);
    }
    r.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (opt.stage)
        opt.stage(std::to_string(r.partition.regions.size()) + " critical regions (" +
                  (opt.partition.file.empty() ? "solved and certified" : "read") + ")");
    if (!problem.levels.active())
        r.first_move = first_move_partition(r.partition, problem.mpqp, opt.partition.tol, opt.partition.threads);
    if (opt.symmetry && is_odd(problem.mpqp) && (!problem.levels.active() || is_odd(problem.levels))) {
        r.info.mirror_axis = mirror_axis(r.first_move);
        if (opt.stage)
            opt.stage("odd symmetry: keeping the half theta[" + std::to_string(r.info.mirror_axis) + "] >= 0");
        r.first_move = half_partition(r.first_move, r.info.mirror_axis, opt.partition.tol);
    }
    const std::size_t d = static_cast<std::size_t>(problem.mpqp.theta_box.lo.size());
    const std::size_t at_least = min_table_bytes(r.first_move.laws.size(), d, opt.real, opt.tables != Tables::Tree);
    if (opt.max_table_bytes > 0 && at_least > opt.max_table_bytes)
        throw TablesTooLarge(std::to_string(r.first_move.laws.size()) + " first-move laws (" +
                             std::to_string(r.partition.regions.size()) + " regions) need at least " +
                             std::to_string(at_least) + " bytes of tables, over the limit of " +
                             std::to_string(opt.max_table_bytes));
    if (!problem.is_crane()) {  // no force limits: the controller clamps at the range its laws reach
        r.info.u_max = first_move_bound(r.first_move, problem.mpqp.theta_box);
        r.info.u_min = -r.info.u_max;
    }
    r.info.u_safe = safe_force(r.info.u_min, r.info.u_max);

    MergeOptions mo;
    mo.threads = opt.partition.threads;
    mo.tol = opt.partition.tol;
    if (opt.stage)
        opt.stage("merging " + std::to_string(r.first_move.regions.size()) + " regions of " +
                  std::to_string(r.first_move.laws.size()) + " first-move laws");
    r.merged = merge_regions(r.first_move, mo, &r.merge);
    r.tree_options = tree_options(r.info, opt.partition.tol, opt.real == Real::Double, opt.partition.threads);
    if (opt.tables != Tables::Lattice) {
        if (opt.stage)
            opt.stage("building the point-location tree over " + std::to_string(r.merged.regions.size()) + " regions");
        r.tree = build_tree(r.merged, r.tree_options, &r.tree_stats);
    }

    r.info.regions = r.partition.regions.size();
    r.infeasible_pieces =
        static_cast<std::size_t>(std::count_if(r.merged.regions.begin(), r.merged.regions.end(),
                                               [&](const LawRegion& reg) { return reg.law == r.merged.no_law(); }));
    r.info.merged_regions = r.merged.regions.size() - r.infeasible_pieces;
    EmitOptions eo;
    eo.prefix = opt.prefix;
    eo.real = opt.real;
    eo.target = opt.target;
    if (opt.tables != Tables::Lattice) {
        emit_controller(r.tree, r.merged, r.info, eo, &r.tree_bytes);
        r.tree_worst = tree_worst_case(static_cast<std::size_t>(r.tree.depth), d);
    }
    if (opt.tables != Tables::Tree) build_lattice_tables(problem, opt, r);
    if (r.lattice_built) {
        emit_lattice_controller(r.lattice, r.facets, r.merged, r.info, eo, &r.lattice_bytes);
        r.lattice_worst = lattice_worst_case(r.facets.size(), r.lattice.laws_used(), r.lattice.terms.size(),
                                             r.lattice.entries(), d);
    }
    r.emitted_lattice = choose_lattice(opt, r);
    if (opt.stage)
        opt.stage(r.emitted_lattice ? "emitting the lattice's " + std::to_string(r.lattice.terms.size()) + " terms and " +
                                          std::to_string(r.lattice.laws_used()) + " laws as C"
                                    : "emitting " + std::to_string(r.tree.nodes.size()) + " nodes and " +
                                          std::to_string(r.merged.laws.size()) + " laws as C");
    r.files = emit_generated(r, eo, &r.bytes);
    return r;
}

}  // namespace empcc
