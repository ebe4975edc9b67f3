// generate with a flash budget: the explorer's best candidate within the budget, generated,
// its header saying what differs from the input file and how closely it follows the full MPC.
#pragma once
#include "explore/explore.hpp"

#include <string>

namespace empcc {

struct BudgetedController {
    ExploreResult exploration;
    CraneProblem formulation;  // the chosen candidate's crane problem
    GenerateResult generated;  // its files include formulation_file_name(prefix)
    bool fits() const { return exploration.chosen >= 0; }  // false: nothing was generated
    bool within_fit() const { return fits() && exploration.chosen_fits; }
    const CandidateResult& chosen() const {
        return exploration.candidates.at(static_cast<std::size_t>(exploration.chosen));
    }
};

// "<prefix>_formulation.json": the reduced formulation as a complete crane file, written next
// to the controller (verify and simulate read it).
std::string formulation_file_name(const std::string& prefix);

// "no candidate formulation of FILE fits ... (the smallest generated one ...)", or when the
// choice is outside the fit (exploration.chosen_fits false), the bounds it exceeds.
std::string no_fit_message(const LoadedProblem& problem, const ExploreResult& exploration);

// Explores (explore_options.flash_budget), then generates the chosen candidate with
// generate_options. InputError unless problem is a crane. When no candidate fits the budget,
// exploration.chosen is -1 and nothing is generated (no_fit_message says why); when none keeps
// the fit's bounds, the closest within the budget is generated and exploration.chosen_fits is
// false (the header says so), unless strict: then nothing is generated either.
BudgetedController generate_within_budget(const LoadedProblem& problem, const ExploreOptions& explore_options,
                                          const GenerateOptions& generate_options, bool strict = false);

}  // namespace empcc
