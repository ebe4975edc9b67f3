// empcc generate on a crane file with a hoist: the family of controllers over the rope-length
// range (family/family.hpp), written into DIR as one controller that takes the rope length.
#include "cli/commands.hpp"
#include "cli/report.hpp"
#include "core/error.hpp"
#include "family/family.hpp"

#include <cstdio>
#include <filesystem>

namespace empcc::cli {

namespace {

void check_family_options(const GenerateCliOptions& opt) {
    if (opt.exact) throw OptionError("--exact: a crane file with a hoist gets a family within --flash-budget");
    if (!opt.partition.empty())
        throw OptionError("--partition: a crane file with a hoist gets a family (one partition per rope length)");
    if (opt.no_symmetry) throw OptionError("--no-symmetry: a family's members are sized with symmetry");
    if (opt.flash_budget && *opt.flash_budget < 1)
        throw OptionError("--flash-budget = " + std::to_string(*opt.flash_budget) + ": must be >= 1");
    if (opt.search.tables == tables_name(Tables::Lattice))
        throw OptionError("--tables lattice: a family's members are trees (the family's runtime walks trees)");
    if (opt.max_members < 2) throw OptionError("--max-members = " + std::to_string(opt.max_members) + ": must be >= 2");
}

FamilyOptions family_options(const LoadedProblem& lp, const GenerateCliOptions& opt) {
    check_family_options(opt);
    FamilyOptions fo;
    if (opt.flash_budget) fo.flash_budget = static_cast<std::size_t>(*opt.flash_budget);
    fo.max_members = static_cast<std::size_t>(opt.max_members);
    // generate's own option reading (explore options of the --real type, the cache, the stages).
    const AutoOptions ao = generate_auto_options(lp, opt, std::make_shared<SolveProgressLine>("solve: "));
    fo.explore = ao.explore;
    fo.cache_dir = ao.cache_dir;
    fo.generate = ao.generate;
    if (!opt.quiet) fo.progress = [](const std::string& s) { std::fprintf(stderr, "  %s\n", s.c_str()); };
    return fo;
}

// Where the file's horizon is too short for a rope: alpha's warning at a member's length, and
// probe lengths where the full MPC itself overshoots dx_max by more than the targets allow, and
// those lengths measured with longer horizons.
void print_horizon_notes(const GeneratedFamily& f, double dx_max) {
    for (std::size_t k = 0; k < f.members.size(); ++k)
        if (!f.members[k].generated.info.alpha_warning.empty())
            std::printf("warning         member %zu (l = %.4g m): %s\n", k, f.grid.grid.lengths[k],
                        f.members[k].generated.info.alpha_warning.c_str());
    for (const RopeCheck& c : f.grid.checks)
        if (c.full_over)
            std::printf(
                "warning         at l = %.4g m the full MPC itself travels %.3f m after the release, more "
                "than dx_max + 0.02 m: the horizon is short for this rope\n",
                c.l, c.full_overshoot);
    for (const HorizonProbe& h : f.horizons) std::printf("horizon         %s\n", h.describe(dx_max).c_str());
}

void print_family(const LoadedProblem& lp, const GeneratedFamily& f, const std::string& dir) {
    const HoistSettings& h = *lp.crane.hoist;
    std::printf("problem         %s, rope %.4g to %.4g m (designed at %.4g m)\n", lp.path.c_str(), h.l_min, h.l_max,
                lp.crane.crane.l);
    std::printf("scheduling      %s\n", f.grid.why.c_str());
    if (!f.grid.met) std::printf("warning         the online stage reached --max-members with targets still missed\n");
    for (std::size_t k = 0; k < f.members.size(); ++k) {
        const BudgetedController& b = f.members[k];
        std::printf("member %-8zu l = %.4g m, alpha %.6g m/s, %s, %zu bytes (of %zu)%s\n", k, f.grid.grid.lengths[k],
                    b.generated.info.alpha, b.fits() ? b.chosen().candidate.name.c_str() : "-",
                    b.generated.bytes.total(), f.member_shares[k], b.within_fit() ? "" : " OUTSIDE THE FIT");
    }
    print_horizon_notes(f, lp.crane.dx_max);
    std::printf("flash           %zu bytes for the family (budget %zu)\n", f.flash, f.flash_budget);
    std::printf("written         %zu files in %s\n", f.files.size(), dir.c_str());
}

}  // namespace

int generate_family_command(const LoadedProblem& lp, const GenerateCliOptions& opt) {
    const FamilyOptions fo = family_options(lp, opt);
    const GeneratedFamily f = generate_family(lp, fo);
    write_controller(opt.output, f.files);
    print_family(lp, f, opt.output);
    return 0;
}

}  // namespace empcc::cli
