#include "family/family.hpp"

#include "core/error.hpp"

#include <cstdio>

namespace empcc {

std::string member_prefix(const std::string& prefix, std::size_t k) { return prefix + "_l" + std::to_string(k); }

namespace {

void say(const FamilyOptions& o, const std::string& line) {
    if (o.progress) o.progress(line);
}

BudgetedController member(const LoadedProblem& problem, const FamilyOptions& o, double l, std::size_t k,
                          std::size_t share) {
    const LoadedProblem at = crane_problem(problem.path, at_length(problem.crane, l));
    ExploreOptions eo = o.explore;
    eo.flash_budget = share;
    eo.cache_dir = o.cache_dir.empty() ? "" : o.cache_dir + "/l" + std::to_string(k);
    GenerateOptions go = o.generate;
    go.prefix = member_prefix(o.generate.prefix, k);
    BudgetedController b = generate_within_budget(at, eo, go);
    if (!b.fits()) {
        char where[120];
        std::snprintf(where, sizeof where, "rope length %.6g m (member %zu, %zu bytes of the family's %zu): ", l, k,
                      share, o.flash_budget);
        throw NumericalError("generate: " + std::string(where) + no_fit_message(at, b.exploration));
    }
    return b;
}

}  // namespace

GeneratedFamily generate_family(const LoadedProblem& problem, const FamilyOptions& o) {
    if (!problem.is_crane() || !problem.crane.hoist)
        throw InputError(problem.path + ": no hoist section: a family needs a rope-length range");
    if (o.generate.real == Real::Q31)
        throw OptionError(
            "--real q31: a family for a hoist is float or double (the members' fixed-point formats differ)");
    GeneratedFamily f;
    say(o, "family: choosing the rope lengths with the full MPC at each (issue 34's targets)");
    f.grid = choose_grid(problem.crane, o.targets, o.max_members, o.progress);
    const std::size_t n = f.grid.grid.size();
    f.member_budget = o.flash_budget / n;
    for (std::size_t k = 0; k < n; ++k) {
        const double l = f.grid.grid.lengths[k];
        char line[160];
        std::snprintf(line, sizeof line, "family: member %zu of %zu at l = %.4g m within %zu bytes", k + 1, n, l,
                      f.member_budget);
        say(o, line);
        f.members.push_back(member(problem, o, l, k, f.member_budget));
        f.grid.grid.alphas[k] = f.members.back().generated.info.alpha;
        f.flash += f.members.back().generated.bytes.total();
    }
    return f;
}

}  // namespace empcc
