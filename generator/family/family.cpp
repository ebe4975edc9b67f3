#include "family/family.hpp"

#include "core/error.hpp"
#include "family/family_emit.hpp"

#include <algorithm>
#include <limits>
#include <cstdio>

namespace empcc {

std::string member_prefix(const std::string& prefix, std::size_t k) { return prefix + "_l" + std::to_string(k); }

namespace {

void say(const FamilyOptions& o, const std::string& line) {
    if (o.progress) o.progress(line);
}

BudgetedController member(const LoadedProblem& problem, const FamilyOptions& o, double l, std::size_t k,
                          std::size_t share) {
    const LoadedProblem at = crane_problem(problem.path, at_rope_length(problem.crane, l));
    ExploreOptions eo = o.explore;
    eo.flash_budget = share;
    eo.jog_gap_target = o.targets.overshoot_gap;  // the family's targets are on the paper's jog
    eo.cache_dir = o.cache_dir.empty() ? "" : o.cache_dir + "/l" + std::to_string(k);
    GenerateOptions go = o.generate;
    go.prefix = member_prefix(o.generate.prefix, k);
    eo.tables = go.tables = Tables::Tree;  // the family's runtime walks trees (one per program)
    BudgetedController b = generate_within_budget(at, eo, go);
    if (!b.fits()) {
        char where[120];
        std::snprintf(where, sizeof where, "rope length %.6g m (member %zu, %zu bytes of the family's %zu): ", l, k,
                      share, o.flash_budget);
        throw NumericalError("generate: " + std::string(where) + no_fit_message(at, b.exploration));
    }
    return b;
}

// The lengths above the design's where the file's horizon is short: a member's alpha warns, the
// full MPC at a checked length overshoots by itself, or it does at the longest rope (where the
// horizon covers the fewest sway periods), each probed once.
std::vector<HorizonProbe> horizon_probes(const CraneProblem& pb, const GeneratedFamily& f, const FamilyOptions& o) {
    std::vector<double> warned;
    for (std::size_t k = 0; k < f.members.size(); ++k)
        if (!f.members[k].generated.info.alpha_warning.empty()) warned.push_back(f.grid.grid.lengths[k]);
    for (const RopeCheck& c : f.grid.checks)
        if (c.full_over) warned.push_back(c.l);
    std::vector<double> lengths = warned;
    lengths.push_back(pb.hoist->l_max);
    std::sort(lengths.begin(), lengths.end());
    lengths.erase(std::unique(lengths.begin(), lengths.end()), lengths.end());
    std::vector<HorizonProbe> probes;
    for (double l : lengths) {
        if (!(l > pb.crane.l)) continue;
        char line[120];
        std::snprintf(line, sizeof line, "family: the horizon at l = %.4g m, longer ones measured", l);
        say(o, line);
        const HorizonProbe h = probe_horizon(pb, l);
        const bool short_there = std::find(warned.begin(), warned.end(), l) != warned.end() ||
                                 h.file.overshoot > pb.dx_max + o.targets.overshoot_over;
        if (short_there) probes.push_back(h);
    }
    return probes;
}

// A member's paper-jog gap to the full MPC at its length, as its exploration measured it.
double jog_gap(const BudgetedController& b) {
    return b.fits() ? b.chosen().fidelity.jog_gap_nominal : std::numeric_limits<double>::infinity();
}

// Budget by need: the flash the equal shares left goes to the members whose paper jog misses the
// family's target, the largest miss first, each explored once more within its own flash plus
// what is left; the new one is kept when its jog comes closer.
void share_leftover(const LoadedProblem& problem, const FamilyOptions& o, GeneratedFamily& f) {
    std::vector<std::size_t> order;
    for (std::size_t k = 0; k < f.members.size(); ++k)
        if (jog_gap(f.members[k]) > o.targets.overshoot_gap) order.push_back(k);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return jog_gap(f.members[a]) > jog_gap(f.members[b]); });
    for (std::size_t k : order) {
        const std::size_t had = f.members[k].generated.bytes.total();
        const std::size_t share = had + (f.flash_budget - f.flash);
        if (share <= f.member_shares[k]) continue;  // no more room than it was explored in
        const double l = f.grid.grid.lengths[k];
        char line[200];
        std::snprintf(line, sizeof line,
                      "family: member %zu of %zu (l = %.4g m) stops the jog %.3g m from the full MPC: explored "
                      "again within %zu bytes (what the others left)",
                      k + 1, f.members.size(), l, jog_gap(f.members[k]), share);
        say(o, line);
        BudgetedController b = member(problem, o, l, k, share);
        if (!(jog_gap(b) < jog_gap(f.members[k]))) continue;
        f.flash = f.flash - had + b.generated.bytes.total();
        f.grid.grid.alphas[k] = b.generated.info.alpha;
        f.member_shares[k] = share;
        f.members[k] = std::move(b);
    }
}

std::vector<GeneratedFile> family_files(const LoadedProblem& problem, const GeneratedFamily& f,
                                        const FamilyOptions& o) {
    std::vector<FamilyMember> members;
    for (std::size_t k = 0; k < f.members.size(); ++k) {
        const GenerateResult& g = f.members[k].generated;
        members.push_back({f.grid.grid.lengths[k], g.info.alpha, member_prefix(o.generate.prefix, k), g.files,
                           f.members[k].fits() ? f.members[k].chosen().candidate.name : ""});
    }
    const GeneratedInfo& first = f.members.front().generated.info;
    FamilyInfo info;
    info.prefix = o.generate.prefix;
    info.real = o.generate.real;
    info.l_min = problem.crane.hoist->l_min;
    info.l_max = problem.crane.hoist->l_max;
    info.design_l = problem.crane.crane.l;
    info.scheduling = f.grid.grid.scheduling;
    info.scheduling_why = f.grid.why;
    if (info.scheduling == Scheduling::Select) info.switch_points = f.grid.grid.switch_points();
    for (const HorizonProbe& h : f.horizons) info.horizon_notes.push_back(h.describe(problem.crane.dx_max));
    info.Ts = first.Ts;
    info.u_min = first.u_min;
    info.u_max = first.u_max;
    info.u_safe = first.u_safe;
    info.input_name = first.input_name;
    info.input_hash = first.input_hash;
    return emit_family(members, info);
}

}  // namespace

std::size_t family_code_bound(std::size_t members) { return 1024 + 12 * members; }

GeneratedFamily generate_family(const LoadedProblem& problem, const FamilyOptions& o) {
    if (!problem.is_crane() || !problem.crane.hoist)
        throw InputError(problem.path + ": no hoist section: a family needs a rope-length range");
    check_family_real(o.generate.real);
    if (o.flash_budget <= family_code_bound(2))
        throw OptionError("--flash-budget = " + std::to_string(o.flash_budget) + ": below the family's own code (" +
                          std::to_string(family_code_bound(2)) + " bytes with two members)");
    GeneratedFamily f;
    say(o, "family: choosing the rope lengths with the full MPC at each (issue 34's targets)");
    f.grid = choose_grid(problem.crane, o.targets, o.max_members, o.progress);
    const std::size_t n = f.grid.grid.size();
    const std::size_t own = family_code_bound(n);
    if (o.flash_budget <= own)
        throw OptionError("--flash-budget = " + std::to_string(o.flash_budget) + ": below the family's own code (" +
                          std::to_string(own) + " bytes)");
    f.flash_budget = o.flash_budget;
    f.member_budget = (o.flash_budget - own) / n;
    f.flash = own;
    for (std::size_t k = 0; k < n; ++k) {
        const double l = f.grid.grid.lengths[k];
        char line[160];
        std::snprintf(line, sizeof line, "family: member %zu of %zu at l = %.4g m within %zu bytes", k + 1, n, l,
                      f.member_budget);
        say(o, line);
        f.members.push_back(member(problem, o, l, k, f.member_budget));
        f.member_shares.push_back(f.member_budget);
        f.grid.grid.alphas[k] = f.members.back().generated.info.alpha;
        f.flash += f.members.back().generated.bytes.total();
    }
    share_leftover(problem, o, f);
    f.horizons = horizon_probes(problem.crane, f, o);
    f.files = family_files(problem, f, o);
    return f;
}

}  // namespace empcc
