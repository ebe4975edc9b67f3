// The explorer: for a crane file, the formulations that behave like its MPC and what their
// controllers cost. Each candidate (candidates.hpp) gets a size estimate, its closed loop
// against the full MPC's (fidelity.hpp) and, when the estimate allows, the real controller
// through the pipeline with a time cap; the best one within a flash budget is chosen.
#pragma once
#include "explore/candidates.hpp"
#include "explore/fidelity.hpp"
#include "pipeline/pipeline.hpp"

#include <functional>
#include <string>
#include <vector>

namespace empcc {

struct ExploreOptions {
    int threads = 2;
    std::size_t flash_budget = 32 * 1024;  // bytes of flash: tables of the number type real and code
    Real real = Real::Float;
    CodeTarget target = CodeTarget::CortexM4F;  // whose code counts (TableBytes::code)
    Tables tables = Tables::Auto;  // the candidates' tables, as generate makes them
    std::size_t max_operations = 0;  // GenerateOptions::max_operations
    double solve_time_limit = 60;  // per candidate's solve [s]; beyond: too large
    // Distinct optimal active sets among this many random parameters estimate a partition's
    // size before any solve; candidates whose sample is mostly new sets are too large to try.
    std::size_t estimate_samples = 2000;
    double too_large_fraction = 0.5;
    std::string cache_dir;  // finished candidates are kept here ("" : none)
    // The operator scripts every candidate and the reference run (empty: builtin_scripts). The
    // jog figures come from the one named "jog", the steady state from the one named "long".
    std::vector<NamedScript> scripts;
    // Why the file's own formulation is already known to be too large (its solve passed a
    // time limit): recorded as its note instead of trying it again. "": try it.
    std::string own_too_large;
    std::size_t max_candidates = 0;  // try only the first (cheapest) ones; 0: all
    // Candidates at least as large as one whose tables exceeded this multiple of the budget
    // are pruned: flash grows with regions, which grow with blocks and velocity steps, but not
    // strictly (a different box or blocking shifts it by some percent), hence the margin.
    double prune_factor = 1.5;
    // > 0: in the order of choice, candidates whose paper jog on the nominal plant stops within
    // this of the full MPC's [m] (Fidelity::jog_gap_nominal) come first, the fit deciding among
    // them as among the rest: a rope-length family's members, whose targets are on that jog.
    double jog_gap_target = 0;
    std::function<void(const std::string&)> progress;  // one line per step (may be empty)
};

enum class CandidateStatus { Generated, TooLarge, Pruned, Failed };

struct CandidateResult {
    Candidate candidate;
    std::string description;
    CandidateStatus status = CandidateStatus::Failed;
    std::string note;  // why it is too large, pruned or failed
    std::size_t estimate = 0;  // distinct active sets in the sample
    std::size_t regions = 0, merged = 0, laws = 0, nodes = 0, depth = 0;
    std::size_t flash = 0, tables = 0;  // tables plus code (what the budget holds), tables alone
    bool lattice = false;  // the tables are a lattice (GenerateResult::emitted_lattice), not a tree
    double seconds = 0;  // generation (solve, merge, tree, emit)
    bool tables_over_budget = false;  // generated over budget, or stopped by the table-byte bound
    bool has_fidelity = false;
    Fidelity fidelity;
};

// A generated candidate's sizes (regions, merged, laws, nodes, depth, flash) from its result.
void record_sizes(const GenerateResult& generated, CandidateResult& r);

struct ExploreResult {
    std::string source;
    Fidelity reference;  // the full formulation's own figures
    std::vector<RunMetrics> reference_runs;  // per plant and script (RunSet order)
    std::vector<std::string> run_names;  // "nominal/jog", ...
    RunSet reference_loops;  // those runs (a chosen controller is measured against them)
    // Cache entries found untrustworthy (their figures differ from the controller's): for stderr.
    std::vector<std::string> warnings;
    ParamBox envelope;  // the box of the -env candidates
    std::vector<CandidateResult> candidates;
    int chosen = -1;  // index into candidates, -1: nothing fits the budget
    std::size_t flash_budget = 0;
    Real real = Real::Float;  // the number type the flash is of
    CodeTarget target = CodeTarget::CortexM4F;
    CraneProblem crane;  // the file's (its limits and dx_max make the fit's bounds)
    // The chosen candidate keeps every fit bound (fit_bounds), or is the file's own formulation;
    // false: none did, and the chosen one is the closest within the budget (unless strict).
    bool chosen_fits = false;
    double jog_gap_target = 0;  // ExploreOptions::jog_gap_target
};

// A candidate's closed loop against the full MPC, bound by bound (fit_bounds for the file's crane
// and the runs of res); meaningful when r.has_fidelity.
std::vector<FitBound> candidate_bounds(const ExploreResult& res, const CandidateResult& r);

// The choice among res.candidates (sets res.chosen, res.chosen_fits): the file's own
// formulation when it fits the budget; else of those within the budget that keep every fit
// bound, the smallest overshoot gap (at 0.1 mm), then RMS force difference, then flash; else the
// one within the budget nearest to keeping its bounds (the smallest deciding ratio).
void choose(ExploreResult& res);

// The size estimate of one formulation: distinct optimal active sets of its QP among
// options.estimate_samples random parameters of its box. A partition has at least that many
// regions; when most samples give a new set, it has far more than the samples.
struct SizeEstimate {
    std::size_t distinct = 0, samples = 0;
    bool too_large = false;  // distinct > too_large_fraction * samples
    std::string describe() const;  // "1169 distinct active sets in 2000 samples"
};
// With levels (mpc.reference = "operator"): the sum over the level problems, each sampled as
// often, too large when any one is.
SizeEstimate estimate_size(const LoadedProblem& problem, const ExploreOptions& options);

// base with another formulation of its crane (path and input hash stay base's).
LoadedProblem reformulated(const LoadedProblem& base, const CraneProblem& pb);

// InputError unless problem is a crane.
ExploreResult explore(const LoadedProblem& problem, const ExploreOptions& options);

// The chosen candidate's figures as measured on its generated controller (`measured`) replace
// the explorer's, which may come from the cache. When they disagree (beyond what tells two
// controllers apart: 0.1 mm of overshoot gap, the choice's resolution, and 1e-3 relative plus
// 1e-6 in the header's other figures; the explicit controller and the clamped online MPC the
// explorer runs agree far closer), the entry is not trusted: a warning says so, the cache entry is
// rewritten with the measurement, and the choice is made again. False when the choice changed.
// Its sizes likewise: `generated` (its flash, regions, laws, nodes, depth) must equal what was
// recorded, or the entry is not trusted either.
bool settle_chosen(ExploreResult& result, const LoadedProblem& problem, const ExploreOptions& options,
                   const Fidelity& measured, const CandidateResult& generated);

// The candidate's crane problem (what `generate` then builds), description included.
CraneProblem chosen_problem(const LoadedProblem& problem, const ExploreResult& result, std::string& description);

// The table as markdown, CSV and JSON.
std::string explore_markdown(const ExploreResult& result);
std::string explore_csv(const ExploreResult& result);
std::string explore_json(const ExploreResult& result);

// Flash against the overshoot gap, the Pareto front marked, as a PNG (gnuplot); false (and
// no file) when no candidate was generated.
bool explore_plot(const ExploreResult& result, const std::string& png);

}  // namespace empcc
