// empcc verify FILE DIR: a generated controller compared with the online QP (random points,
// facets, the jog), regenerated, and for a reduced formulation its closed loop against the full MPC.
#include "cli/commands.hpp"
#include "cli/report.hpp"
#include "core/error.hpp"
#include "explore/fidelity.hpp"
#include "tools/controller_trust.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

namespace empcc::cli {

namespace {

struct VerifyArgs {
    std::string file, dir;
    std::optional<unsigned long long> seed;  // of the random points; default: drawn afresh
    std::string partition;
    std::string scripts;  // operator scripts of the closed-loop report ("": built-in)
    long long samples = 100000;
    std::optional<double> tol;
    int threads = 2;
    bool quiet = false;
};

// The closed loop of a reduced formulation's controller against the full MPC of the input file.
void run_fidelity(const LoadedProblem& full, const LoadedProblem& reduced, const NativeController& ctl,
                  const VerifyArgs& opt) {
    if (!opt.quiet) std::fprintf(stderr, "  verify: closed loop against the full MPC of %s\n", full.path.c_str());
    const double alpha = solve_alpha(release_problem(reduced.crane), reduced.crane.dx_max).alpha;
    const FidelityReport f = fidelity_to_full_mpc(
        full.crane, reduced.crane, [&ctl] { return in_the_loop(ctl); }, alpha, opt.threads,
        opt.scripts.empty() ? std::vector<NamedScript>{} : read_operator_scripts(opt.scripts));
    print_fidelity(full, f);
}

VerifyOptions verify_options(const LoadedProblem& lp, const VerifyArgs& opt) {
    VerifyOptions vo;
    vo.samples = static_cast<std::size_t>(opt.samples);
    // A fresh seed by default: a controller cannot know in advance where it will be tried.
    vo.seed = opt.seed.value_or((static_cast<std::uint64_t>(std::random_device{}()) << 32) ^ std::random_device{}());
    vo.threads = opt.threads;
    vo.tol = opt.tol;
    vo.levels = lp.levels;
    if (!opt.quiet)
        vo.progress = [](const std::string& set, std::size_t n) {
            std::fprintf(stderr, "  verify: %s, %zu points\n", set.c_str(), n);
        };
    return vo;
}

void check_verify_options(const VerifyArgs& opt) {
    require_samples(opt.samples, 1);
    require_threads(opt.threads);
    if (opt.tol && !(*opt.tol > 0 && std::isfinite(*opt.tol)))
        throw OptionError("--tol = " + std::to_string(*opt.tol) + ": must be a finite number > 0 (units of u0)");
}

void fail_unless_passed(const VerifyReport& rep, const VerifyArgs& opt) {
    if (rep.passed()) return;
    char what[160];
    std::snprintf(what, sizeof what, " (max |du0| = %.3g, tolerance %.3g; %zu failures; %zu settings differ)",
                  rep.overall.max_error, rep.tol, rep.overall.failures, rep.mismatches.size());
    throw NumericalError("verify: " + opt.dir + " does not match the online QP of " + opt.file + what);
}

int cmd_verify(const VerifyArgs& opt) {
    check_verify_options(opt);
    const LoadedProblem full = load_problem(opt.file);
    const TrustedController t = load_controller_for(full, opt.dir);
    const NativeController& ctl = t.controller;
    const std::optional<LoadedProblem>& reduced = t.formulation;
    t.check_partition_file(opt.partition, opt.dir);
    const LoadedProblem& lp = t.solved(full);
    const Partition part = cli_partition(lp, opt.partition, opt.threads, opt.quiet);
    const VerifyOptions vo = verify_options(lp, opt);
    const VerifyReport rep = verify_controller(lp.mpqp, lp.is_crane() ? &lp.crane : nullptr, &part, ctl, vo);
    print_verify_report(lp.path, opt.dir, ctl, part, rep, opt.partition, opt.tol.has_value(), opt.threads, vo.seed);
    if (!opt.quiet) std::fprintf(stderr, "  verify: generating the controller of %s again\n", lp.path.c_str());
    const Regeneration regen = compare_with_regenerated(t.generated_from(full), part, ctl, opt.threads);
    print_regeneration(regen, opt.file, reduced.has_value());
    if (reduced) run_fidelity(full, *reduced, ctl, opt);
    fail_unless_passed(rep, opt);
    std::printf("result          passed\n");
    return 0;
}

}  // namespace

int verify_fallback(const std::string& file, const std::string& dir, int threads, bool quiet,
                    const std::string& scripts) {
    VerifyArgs vo;
    vo.file = file;
    vo.dir = dir;
    vo.samples = 20000;
    vo.threads = threads;
    vo.quiet = quiet;
    vo.scripts = scripts;
    return cmd_verify(vo);
}

Command add_verify(CLI::App& app) {
    auto o = std::make_shared<VerifyArgs>();
    auto* verify =
        app.add_subcommand("verify", "compare a generated controller with the online QP (random, facets, jog)");
    add_problem_file(verify, o->file);
    verify->add_option("DIR", o->dir, "directory of the generated controller (empcc generate -o)")->required();
    verify->add_option("--samples", o->samples, "random parameters in the box (default 100000)");
    verify->add_option("--seed", o->seed, "seed of the random parameters (default: a fresh one, printed)");
    verify->add_option("--partition", o->partition, "partition file for the facet points instead of solving");
    verify->add_option("--scripts", o->scripts,
                       "operator scripts of the closed-loop report of a reduced formulation (JSON)");
    verify->add_option("--tol", o->tol, "largest |du0| accepted (default 1e-3 u_max float, 1e-6 u_max double)");
    add_threads_quiet(verify, o->threads, o->quiet);
    return {verify, [o] { return cmd_verify(*o); }};
}

}  // namespace empcc::cli
