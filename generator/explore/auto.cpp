#include "explore/auto.hpp"

#include "core/error.hpp"

namespace empcc {

namespace {

void tell(const AutoOptions& o, const std::string& line) {
    if (o.notice) o.notice(line);
}

AutoController explore_within(const LoadedProblem& lp, std::size_t budget, const std::string& own_too_large,
                              const AutoOptions& o) {
    ExploreOptions eo = o.explore;
    eo.flash_budget = budget;
    eo.own_too_large = own_too_large;
    eo.cache_dir = o.cache_dir;
    AutoController r;
    r.budgeted = generate_within_budget(lp, eo, o.generate, o.strict);
    return r;
}

}  // namespace

std::optional<std::size_t> auto_budget(const LoadedProblem& lp, const AutoOptions& o) {
    if (o.flash_budget) return o.flash_budget;
    if (o.exact || !o.generate.partition.file.empty() || !lp.is_crane()) return std::nullopt;
    const SizeEstimate e = estimate_size(lp, ExploreOptions{});
    if (!e.too_large) return std::nullopt;
    tell(o, lp.path + " as written is too large to be explicit (estimate: " + e.describe() +
                "); finding the formulation closest to its MPC within " +
                std::to_string(ExploreOptions{}.flash_budget) + " bytes (--exact keeps it as written)");
    return ExploreOptions{}.flash_budget;
}

AutoController generate_auto(const LoadedProblem& lp, const AutoOptions& o) {
    if (const std::optional<std::size_t> budget = auto_budget(lp, o)) return explore_within(lp, *budget, "", o);
    const bool may_fall_back = lp.is_crane() && !o.exact && o.generate.partition.file.empty();
    GenerateOptions own = o.generate;
    if (may_fall_back) own.partition.time_limit = o.explore.solve_time_limit;
    // --tables auto: the faster representation where both fit the default budget, as the
    // explorer's candidates are sized
    own.flash_budget = ExploreOptions{}.flash_budget;
    try {
        AutoController r;
        r.own = generate_controller(lp, own);
        return r;
    } catch (const LimitReached& e) {
        if (!may_fall_back) throw;
        tell(o, lp.path + " as written is too large to be explicit (" + e.what() +
                    "); finding the formulation closest to its MPC within " +
                    std::to_string(ExploreOptions{}.flash_budget) + " bytes (--exact waits for it)");
        return explore_within(lp, ExploreOptions{}.flash_budget, e.what(), o);
    }
}

}  // namespace empcc
