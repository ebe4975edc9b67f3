// empcc solve FILE: the explicit solution, every critical region over the parameter box.
#include "cli/commands.hpp"
#include "cli/report.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "engine/partition_io.hpp"
#include "reference/reference_qp.hpp"

#include <cmath>
#include <memory>

namespace empcc::cli {

namespace {

struct SolveArgs {
    std::string file, output;
    int threads = 2;
    bool quiet = false;
    long long samples = 100000;
    bool no_certificate = false;
    double time_limit = 0;
};

void check_solve_options(const SolveArgs& opt) {
    require_threads(opt.threads);
    require_samples(opt.samples, 0);
    if (!(opt.time_limit >= 0) || !std::isfinite(opt.time_limit))
        throw OptionError("--time-limit = " + std::to_string(opt.time_limit) + ": must be a finite number >= 0");
    if (!opt.output.empty()) check_partition_path(opt.output);
    if (!opt.output.empty()) require_writable("-o", opt.output, false);
    if (!opt.output.empty() && opt.no_certificate)
        throw OptionError("-o " + opt.output + ": only a certified partition is written; drop --no-certificate");
}

bool run_sample_check(const MpQP& qp, const Partition& part, const SolveArgs& opt) {
    const double tol = law_match_tolerance(qp, part.tolerances);
    const SampleCheck c = sample_check(qp, reference_oracle(), part, static_cast<std::size_t>(opt.samples), tol,
                                       seeds::solve_check, opt.threads);
    print_sample_check(c, tol);
    return c.passed();
}

CertifiedPartition solve_with_progress(const MpQP& qp, const SolveArgs& opt, double& min_radius) {
    MpqpOptions mo;
    mo.threads = opt.threads;
    mo.time_limit = opt.time_limit;
    const auto line = std::make_shared<SolveProgressLine>("");
    mo.progress = solve_progress(opt.quiet, line);
    min_radius = mo.tol.min_radius;
    CertifiedPartition cp;
    if (!opt.no_certificate)
        cp = solve_certified(qp, reference_oracle(), mo);
    else
        cp.partition = solve_mpqp(qp, reference_oracle(), mo);
    if (mo.progress) line->close(cp.partition.regions.size(), cp.partition.seconds);
    return cp;
}

// The checks of a finished solve, reported; whether it passed.
bool check_partition(const MpQP& qp, const CertifiedPartition& cp, const SolveArgs& opt) {
    const Partition& part = cp.partition;
    // Without the certificate only an exploration without loose ends passes (nothing is written then).
    bool ok = part.frontier == 0 && (!opt.no_certificate || part.unresolved.empty());
    if (part.frontier > 0)
        std::printf("stopped         --time-limit %g s reached with %zu tasks left: incomplete\n", opt.time_limit,
                    part.frontier);
    if (!opt.no_certificate && part.frontier == 0) {
        print_certificate(cp);
        ok = certified(cp);
    }
    if (opt.samples > 0 && part.frontier == 0) ok = run_sample_check(qp, part, opt) && ok;
    return ok;
}

int cmd_solve(const SolveArgs& opt) {
    check_solve_options(opt);
    std::optional<OutputClaim> claim;  // core/files.hpp: no input overwritten, one run per directory
    if (!opt.output.empty()) claim.emplace("-o", opt.output, false, std::vector<std::string>{opt.file});
    const LoadedProblem lp = load_problem(opt.file);
    if (lp.levels.active())
        throw InputError(opt.file +
                         ": mpc.reference = \"operator\" is one problem per w1 value; generate, verify and "
                         "plot solve them (solve takes a continuous reference only)");
    double min_radius = 0;
    const CertifiedPartition cp = solve_with_progress(lp.mpqp, opt, min_radius);
    print_partition_summary(opt.file, lp.mpqp, cp.partition, min_radius, opt.threads);
    if (!check_partition(lp.mpqp, cp, opt)) {
        std::printf("result          FAILED: the partition is not proven complete; nothing written\n");
        return exit_numerical;
    }
    if (!opt.output.empty()) {
        write_partition(opt.output, lp.mpqp, cp.partition);
        std::printf("written         %s\n", opt.output.c_str());
    }
    return 0;
}

}  // namespace

Command add_solve(CLI::App& app) {
    auto a = std::make_shared<SolveArgs>();
    auto* solve = app.add_subcommand("solve", "explicit solution: every critical region over the parameter box");
    add_problem_file(solve, a->file);
    solve->add_option("-o,--output", a->output, "write the partition (.json or .bin)");
    solve->add_option("--time-limit", a->time_limit, "stop exploring after this many seconds (incomplete)");
    solve->add_option("--samples", a->samples,
                      "random parameters checked against the reference QP (default 100000; 0 skips)");
    solve->add_flag("--no-certificate", a->no_certificate,
                    "skip the facet-coverage certificate and its repair rounds (then nothing is written)");
    add_threads_quiet(solve, a->threads, a->quiet);
    return {solve, [a] { return cmd_solve(*a); }};
}

}  // namespace empcc::cli
