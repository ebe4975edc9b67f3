// generate's budget decision as one library call: a crane file whose own formulation is
// estimated too large to be explicit, or whose solve passes the explorer's time limit, is
// explored within the flash budget and the closest formulation to its MPC generated instead.
// Nothing here prints or writes files; notice says on the way why the explorer takes over.
#pragma once
#include "explore/budget.hpp"

#include <functional>
#include <optional>
#include <string>

namespace empcc {

struct AutoOptions {
    std::optional<std::size_t> flash_budget;  // explore within it (a crane file only)
    bool exact = false;  // the file's own formulation whatever its size (no estimate, no time limit)
    bool strict = false;  // with a budget: nothing unless a candidate keeps the fit
    ExploreOptions explore;  // its flash_budget, own_too_large and cache_dir are set here
    std::string cache_dir;  // the explorer's cache
    GenerateOptions generate;  // of the file's own formulation, or of the chosen candidate
    std::function<void(const std::string&)> notice;  // "... as written is too large ...; finding ..."
};

struct AutoController {
    std::optional<BudgetedController> budgeted;  // when explored
    GenerateResult own;  // else: the file's own formulation
    bool explored() const { return budgeted.has_value(); }
    // What generate writes (empty when the exploration found nothing to generate).
    const GenerateResult& generated() const { return budgeted ? budgeted->generated : own; }
};

// The budget to explore within before any solve, or none to try the file's own formulation:
// options.flash_budget; none for exact, a partition file (generate.partition.file) and generic
// mpQP files; else ExploreOptions{}.flash_budget when the file's own formulation is estimated
// too large (estimate_size, said on notice).
std::optional<std::size_t> auto_budget(const LoadedProblem& problem, const AutoOptions& options);

// The file's own controller, or the explorer's best formulation within the budget (see
// auto_budget); a crane file not estimated too large still gets its solve capped at
// explore.solve_time_limit unless exact or from a partition file: past it (LimitReached) the
// explorer takes over within ExploreOptions{}.flash_budget. Errors of the own formulation
// propagate otherwise.
AutoController generate_auto(const LoadedProblem& problem, const AutoOptions& options);

}  // namespace empcc
