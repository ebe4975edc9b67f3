// empcc command-line tool: parses, calls the library (pipeline/, tools/), prints. Exit codes:
// 0 success, 1 usage error, 2 bad input file or value, 3 numerical failure.
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/text.hpp"
#include "crane/alpha.hpp"
#include "crane/scenario.hpp"
#include "crane/sim.hpp"
#include "crane/zv.hpp"
#include "engine/sampled_check.hpp"
#include "engine/partition_io.hpp"
#include "explore/budget.hpp"
#include "explore/candidates.hpp"
#include "pipeline/pipeline.hpp"
#include "reference/reference_qp.hpp"
#include "tools/native.hpp"
#include "tools/plot.hpp"
#include "tools/verify.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <unistd.h>

using namespace empcc;

namespace {

constexpr int exit_usage = 1, exit_input = 2, exit_numerical = 3;

// The solve's progress on stderr (unless --quiet): rewritten in place on a terminal; in a log
// (stderr not a terminal) one line at the first report, then every 10 s, and one at the end.
class SolveProgressLine {
public:
    explicit SolveProgressLine(std::string label) : label_(std::move(label)), tty_(isatty(STDERR_FILENO)) {}
    void report(std::size_t regions, std::size_t frontier, double t) {
        if (!tty_ && shown_ && t < last_ + 10) return;
        std::fprintf(stderr, "%s  %s%zu regions, frontier %zu, %.0f regions/s, %.1f s%s", tty_ ? "\r" : "",
                     label_.c_str(), regions, frontier, t > 0 ? static_cast<double>(regions) / t : 0.0, t,
                     tty_ ? "   " : "\n");
        shown_ = true;
        last_ = t;
    }
    // Ends the line drawn in place, before other progress lines follow.
    void end_line() {
        if (tty_ && shown_) std::fprintf(stderr, "\n");
        shown_ = false;
    }
    void close(std::size_t regions, double seconds) {
        end_line();
        if (!tty_) std::fprintf(stderr, "  %s%zu regions, done in %.1f s\n", label_.c_str(), regions, seconds);
    }

private:
    std::string label_;
    bool tty_, shown_ = false;
    double last_ = 0;
};

// A progress callback of the engine drawing on line (empty when quiet).
SolveProgress solve_progress(bool quiet, const std::shared_ptr<SolveProgressLine>& line) {
    if (quiet) return {};
    return [line](std::size_t regions, std::size_t frontier, double t) { line->report(regions, frontier, t); };
}

void require_threads(int threads) {
    if (threads < 1) throw OptionError("--threads = " + std::to_string(threads) + ": must be >= 1");
}

Eigen::VectorXd parse_theta(const std::string& text, const ParamBox& box) {
    std::vector<double> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        size_t used = 0;
        double x = 0;
        try {
            x = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != item.size() || !std::isfinite(x))
            throw OptionError("--theta: '" + item + "' is not a finite number");
        v.push_back(x);
    }
    if (v.size() != static_cast<size_t>(box.lo.size()))
        throw OptionError("--theta = " + text + ": expected " + std::to_string(box.lo.size()) +
                          " comma-separated values (" + [&] {
                              std::string s;
                              for (const auto& n : box.names) s += (s.empty() ? "" : ", ") + n;
                              return s;
                          }() + ")");
    return Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void print_crane_summary(const CraneProblem& pb) {
    const LinearModel lin = linearise(pb.crane);
    const DiscreteModel d = discretise_zoh(lin, pb.mpc.Ts);
    const auto& c = pb.crane;
    std::printf("crane file      %s\n", pb.source.c_str());
    std::printf("crane           mC = %g kg, mp = %g kg, l = %g m, Cc = %g N s/m, Cp = %g N m s/rad, g = %g m/s^2\n",
                c.mC, c.mp, c.l, c.Cc, c.Cp, c.g);
    std::printf("limits          u in [%g, %g] N, cart velocity in [%g, %g] m/s\n", pb.limits.u_min,
                pb.limits.u_max, pb.limits.xdot_min, pb.limits.xdot_max);
    const std::string moves = static_cast<int>(pb.mpc.blocks.size()) == pb.mpc.c
                                  ? "no move blocking"
                                  : "the moves in " + std::to_string(pb.mpc.blocks.size()) + " blocks";
    std::printf("MPC             Ts = %g s, p = %d, c = %d, %s, tail %s, lambda2 = %g, lambda_u = %g\n", pb.mpc.Ts,
                pb.mpc.p, pb.mpc.c, moves.c_str(), pb.mpc.tail == Tail::Zero ? "zero" : "hold", pb.mpc.lambda2,
                pb.mpc.lambda_u);
    std::printf("                reference %s\n", pb.mpc.reference == ReferenceHandling::Continuous
                                                    ? "continuous (w1 anywhere in its box)"
                                                    : "operator (w1 only 0 and +-alpha: one table per value)");
    std::printf("                cart-velocity limit on %zu of %d prediction steps; dx_max = %g m\n",
                pb.mpc.velocity_steps.size(), pb.mpc.p, pb.dx_max);
    std::printf("pendulum        natural period %.6g s (linear model, undamped)\n", pendulum_period(c));
    const Eigen::EigenSolver<Mat4> es(d.Ad);
    std::printf("discrete poles ");
    for (int i = 0; i < 4; ++i) {
        const auto z = es.eigenvalues()(i);
        std::printf(" %.9g%+.9gi", z.real(), z.imag());
    }
    std::printf("\n                (|z| = ");
    for (int i = 0; i < 4; ++i) std::printf("%s%.9g", i ? ", " : "", std::abs(es.eigenvalues()(i)));
    std::printf(")\n");
}

void print_dimensions(const MpQP& qp) {
    std::printf("mpQP            %d variables, %d constraint rows, %d parameters\n", qp.n_vars(), qp.n_rows(),
                qp.n_params());
    std::printf("parameter box  ");
    for (int i = 0; i < qp.n_params(); ++i)
        std::printf(" %s in [%g, %g]%s", qp.theta_box.names[i].c_str(), qp.theta_box.lo(i), qp.theta_box.hi(i),
                    i + 1 < qp.n_params() ? "," : "\n");
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(qp.H);
    const Eigen::VectorXd ev = es.eigenvalues();
    std::printf("Hessian         eigenvalues in [%.3g, %.3g], condition number %.3g\n", ev.minCoeff(), ev.maxCoeff(),
                ev.maxCoeff() / ev.minCoeff());
}

int cmd_check(const std::string& file) {
    const LoadedProblem lp = load_problem(file);
    if (lp.is_crane()) print_crane_summary(lp.crane);
    else std::printf("mpQP file       %s\n", file.c_str());
    print_dimensions(lp.mpqp);
    std::printf("ok\n");
    return 0;
}

int cmd_qp(const std::string& file, const std::string& theta_text) {
    const LoadedProblem lp = load_problem(file);
    const Eigen::VectorXd theta = parse_theta(theta_text, lp.mpqp.theta_box);
    const QPSolution s = solve_reference_qp(lp.mpqp, theta);
    std::printf("theta           ");
    for (Eigen::Index i = 0; i < theta.size(); ++i)
        std::printf("%s%s = %.9g", i ? ", " : "", lp.mpqp.theta_box.names[i].c_str(), theta(i));
    std::printf("\nu0              %.9g\n", s.U(0));
    std::printf("objective       %.9g\n", s.objective);
    std::printf("active set      %zu rows:", s.active.size());
    for (int r : s.active) std::printf(" %s", lp.mpqp.row_names[r].c_str());
    std::printf("\nKKT residual    %.3g (stationarity %.3g, primal %.3g, complementarity %.3g)\n", s.kkt_residual(),
                s.stationarity, s.primal, s.complementarity);
    std::printf("U              ");
    for (Eigen::Index i = 0; i < s.U.size(); ++i) std::printf(" %.9g", s.U(i));
    std::printf("\n");
    return 0;
}

// Row names as ranges: u_min@U0 u_min@U1 u_min@U2 -> u_min@U0..2.
std::string compress_rows(const std::vector<std::string>& names) {
    auto split = [](const std::string& n) {
        const size_t d = n.find_last_not_of("0123456789") + 1;
        return std::pair{n.substr(0, d), d < n.size() ? std::stol(n.substr(d)) : -1L};
    };
    std::string out;
    for (size_t i = 0; i < names.size();) {
        const auto [stem, first] = split(names[i]);
        size_t j = i + 1;
        while (first >= 0 && j < names.size() && split(names[j]) == std::pair{stem, first + long(j - i)}) ++j;
        out += " " + names[i] + (j - i > 1 ? ".." + std::to_string(first + long(j - i) - 1) : "");
        i = j;
    }
    return out;
}

struct AlphaOptions {
    std::optional<double> dx_max;  // default: the file's
    bool table = false, study = false, closed_loop = false;
    int points = 30;
};

void print_alpha_table(const ReleaseProblem& rp, int points) {
    std::printf("\ndx_max -> alpha (monotone; above the last row alpha = xdot_max)\n%-12s %s\n", "dx_max [m]",
                "alpha [m/s]");
    for (const AlphaTableEntry& e : alpha_table(rp, points)) std::printf("%-12.9g %.9g\n", e.dx_max, e.alpha);
}

void print_study(const CraneProblem& pb, double dx_max) {
    const std::vector<ModellingChoice> rows = modelling_choice_study(pb, dx_max);
    std::printf("\nmodelling choices at dx_max = %g m (one change at a time)\n", dx_max);
    for (const ModellingChoice& r : rows)
        std::printf("  %-11.9g %+.2e  %s\n", r.alpha, r.alpha - rows.front().alpha, r.name.c_str());
}

void print_closed_loop(const CraneProblem& pb, const ReleaseProblem& rp, double alpha) {
    std::fflush(stdout);  // the runs take minutes at c = 50: show the rest first
    const JogScenario jog{alpha};
    const ClosedLoopCheck c = closed_loop_check(pb, rp, jog);
    std::printf("\nclosed loop     jog w1 = %.9g m/s on [%g, %g) s, run to %g s; online MPC every %g s, RK4 1 ms\n",
                alpha, jog.t_press, jog.t_release, jog.t_end, pb.mpc.Ts);
    std::printf("                overshoot after release: predicted (18) %.6f m\n", c.predicted);
    for (const auto& [name, o] : {std::pair{"linear", c.linear}, std::pair{"nonlinear", c.nonlinear}})
        std::printf("  %-13s max %.6f m, final %.6f m; release state xdot = %.6f m/s, theta = %.3g rad, "
                    "thetadot = %.3g rad/s\n",
                    name, o.max, o.final, o.x_release(1), o.x_release(2), o.x_release(3));
}

void print_alpha_result(const CraneProblem& pb, const ReleaseProblem& rp, const AlphaResult& r, double dx_max,
                        bool from_option) {
    std::printf("crane file      %s\n", pb.source.c_str());
    std::printf("dx_max          %.9g m%s\n", dx_max, from_option ? " (--dx-max)" : "");
    std::printf("alpha           %.9g m/s\n", r.alpha);
    std::printf("overshoot       %.9g m predicted at alpha (18), peak at step %d of %d\n", r.at_alpha.max,
                r.at_alpha.peak_step, pb.mpc.p);
    if (!r.warning.empty()) std::printf("warning         %s\n", r.warning.c_str());
    if (r.limit_active)
        std::printf("limit           active (alpha = xdot_max = %g m/s would overshoot %.9g m)\n", rp.xdot_max,
                    r.reachable);
    else
        std::printf("limit           inactive: alpha = xdot_max overshoots only %.9g m\n", r.reachable);
    std::printf("active rows     %zu at the release state:%s\n", r.active_rows.size(),
                compress_rows(r.active_rows).c_str());
    std::printf("bracketing      alpha = %.12g m/s, f = %.3g m, %d reference QP solves\n", r.bracketing.alpha,
                r.bracketing.f, r.bracketing.evaluations);
    std::printf("Ipopt           alpha = %.12g m/s, %s, %d iterations, complementarity %.3g (eps %.0e), "
                "overshoot %.12g m\n",
                r.ipopt.alpha, r.ipopt.status.c_str(), r.ipopt.iterations, r.ipopt.complementarity, r.ipopt.eps,
                r.ipopt.overshoot);
    std::printf("agreement       |Ipopt - bracketing| = %.2g m/s\n", std::abs(r.ipopt.alpha - r.bracketing.alpha));
}

int cmd_alpha(const std::string& file, const AlphaOptions& opt) {
    if (detect_problem_kind(file) != ProblemKind::Crane)
        throw InputError(file + ": alpha needs a crane file (the release state is a crane state)");
    if (opt.points < 2) throw OptionError("--points = " + std::to_string(opt.points) + ": must be >= 2");
    const CraneProblem pb = load_crane_problem(file);
    const double dx_max = opt.dx_max.value_or(pb.dx_max);
    const ReleaseProblem rp = release_problem(pb);
    const AlphaResult r = [&] {
        try {
            return solve_alpha(rp, dx_max);
        } catch (const InputError& e) {  // dx_max out of the reachable range
            if (opt.dx_max) throw OptionError(std::string("--dx-max: ") + e.what());
            throw;
        }
    }();
    print_alpha_result(pb, rp, r, dx_max, opt.dx_max.has_value());
    if (opt.table) print_alpha_table(rp, opt.points);
    if (opt.study) print_study(pb, dx_max);
    if (opt.closed_loop) print_closed_loop(pb, rp, r.alpha);
    return 0;
}

struct SolveOptions {
    std::string output;
    int threads = 2;
    bool quiet = false;
    long long samples = 100000;
    bool certificate = true;
    double time_limit = 0;
};

// An output path is checked before minutes of work: it must be a directory (or a file, for
// want_dir false) that exists and is writable, or one whose nearest existing ancestor is a
// writable directory. Nothing is created here.
void require_writable(const std::string& option, const std::string& path, bool want_dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path p = fs::absolute(path, ec);
    if (fs::exists(p, ec)) {
        if (want_dir != fs::is_directory(p, ec))
            throw InputError(option + " " + path + ": exists and is " + (want_dir ? "not a directory" : "a directory"));
        if (::access(p.c_str(), W_OK) != 0) throw InputError(option + " " + path + ": not writable");
        return;
    }
    fs::path a = p.parent_path();
    while (!a.empty() && a != a.root_path() && !fs::exists(a, ec)) a = a.parent_path();
    if (!fs::is_directory(a, ec) || ::access(a.c_str(), W_OK | X_OK) != 0)
        throw InputError(option + " " + path + ": cannot be created (" + a.string() + " is not a writable directory)");
}

// Random samples are drawn all at once (a few hundred bytes each with their results): 1e7 is
// a few GB at most and a day of reference QPs at c = 50.
constexpr long long max_samples = 10'000'000;

void require_samples(long long samples, long long at_least) {
    if (samples < at_least || samples > max_samples)
        throw OptionError("--samples = " + std::to_string(samples) + ": must satisfy " + std::to_string(at_least) +
                          " <= samples <= " + std::to_string(max_samples));
}

void check_solve_options(const SolveOptions& opt) {
    require_threads(opt.threads);
    require_samples(opt.samples, 0);
    if (!(opt.time_limit >= 0) || !std::isfinite(opt.time_limit))
        throw OptionError("--time-limit = " + std::to_string(opt.time_limit) + ": must be a finite number >= 0");
    if (!opt.output.empty()) check_partition_path(opt.output);
    if (!opt.output.empty()) require_writable("-o", opt.output, false);
    if (!opt.output.empty() && !opt.certificate)
        throw OptionError("-o " + opt.output + ": only a certified partition is written; drop --no-certificate");
}

void print_partition_summary(const std::string& file, const MpQP& qp, const Partition& part, double min_radius,
                             int threads) {
    const PartitionSummary s = summarize(part);
    std::printf("problem         %s: %d variables, %d rows, %d parameters\n", file.c_str(), qp.n_vars(), qp.n_rows(),
                qp.n_params());
    std::printf("regions         %zu (full-dimensional, Chebyshev radius > %g)\n", s.regions, min_radius);
    std::printf("first-move laws %zu distinct; %zu regions with a constant (saturated) first move\n",
                s.first_move_laws, s.constant_first_move);
    std::printf("facets          max %zu per region, mean %.1f\n", s.max_facets, s.mean_facets);
    std::printf("radii           min %.3g, median %.3g\n", s.min_radius, s.median_radius);
    std::printf("exploration     %zu QPs across facets, %zu candidates not full-dimensional, %zu facets on the"
                " infeasible boundary, %zu unresolved\n",
                part.fallback_solves, part.rejected_candidates, part.infeasible_facets, part.unresolved.size());
    std::printf("degeneracy      %zu regions dropped as copies of another active set's region, %zu same-law"
                " partial overlaps kept\n",
                part.duplicate_regions, part.overlapping_regions);
    std::printf("time            %.2f s (%.0f regions/s, %d threads)\n", part.seconds,
                static_cast<double>(s.regions) / std::max(part.seconds, 1e-9), threads);
}

void print_certificate(const CertifiedPartition& cp) {
    const CoverageCertificate& c = cp.certificate;
    if (cp.repairs > 0)
        std::printf("repair          %d exploration round(s) from the regions the certificate found missing: "
                    "%zu regions added\n",
                    cp.repairs, cp.repaired_regions);
    std::printf("certificate     %zu facets: %zu covered across (%zu only by several regions), %zu on the "
                "feasibility boundary, %zu uncovered (%zu of them with a region missing across), %zu "
                "undecided; %zu overlapping facet pairs (%zu more thinner than 1e-10, %zu more with the same "
                "optimiser, within %.1e); %zu region(s) at the probe point (%.2f s)\n",
                c.facets, c.covered, c.facet_to_facet_failures, c.feasibility_boundary, c.uncovered, c.missing,
                c.undecided, c.overlapping_facets, c.thin_overlaps, c.same_optimiser_overlaps, c.same_optimiser_gap,
                c.multiplicity, c.seconds);
    if (!c.holes.empty())
        std::printf("                first hole at theta = (%s), on facet %d of region %zu\n",
                    join(c.holes[0].point).c_str(), c.holes[0].facet, c.holes[0].region);
}

bool run_sample_check(const MpQP& qp, const Partition& part, const SolveOptions& opt) {
    const double tol = law_match_tolerance(qp, part.tolerances);
    const SampleCheck c = sample_check(qp, reference_oracle(), part, static_cast<std::size_t>(opt.samples), tol, seeds::solve_check, opt.threads);
    std::printf("sampled check   %zu samples (%zu decided by the exact QP, the others by the fast QP and the law's KKT "
                "residual): %zu infeasible, %zu not located, %zu laws off by more than %.3g; max |U - U_ref| = %.3g\n",
                c.samples, c.exact, c.infeasible, c.not_located, c.mismatched, tol, c.max_error);
    return c.passed();
}

int cmd_solve(const std::string& file, const SolveOptions& opt) {
    check_solve_options(opt);
    std::optional<OutputClaim> claim;  // core/files.hpp: no input overwritten, one run per directory
    if (!opt.output.empty()) claim.emplace("-o", opt.output, false, std::vector<std::string>{file});
    const LoadedProblem lp = load_problem(file);
    if (lp.levels.active())
        throw InputError(file + ": mpc.reference = \"operator\" is one problem per w1 value; generate, verify and "
                         "plot solve them (solve takes a continuous reference only)");
    const MpQP& qp = lp.mpqp;
    MpqpOptions mo;
    mo.threads = opt.threads;
    mo.time_limit = opt.time_limit;
    const auto line = std::make_shared<SolveProgressLine>("");
    mo.progress = solve_progress(opt.quiet, line);
    CertifiedPartition cp;
    if (opt.certificate) cp = solve_certified(qp, reference_oracle(), mo);
    else cp.partition = solve_mpqp(qp, reference_oracle(), mo);
    const Partition& part = cp.partition;
    if (mo.progress) line->close(part.regions.size(), part.seconds);
    print_partition_summary(file, qp, part, mo.tol.min_radius, opt.threads);
    // Without the certificate only an exploration without loose ends passes (nothing is written then).
    bool ok = part.frontier == 0 && (opt.certificate || part.unresolved.empty());
    if (part.frontier > 0)
        std::printf("stopped         --time-limit %g s reached with %zu tasks left: incomplete\n", opt.time_limit,
                    part.frontier);
    if (opt.certificate && part.frontier == 0) {
        print_certificate(cp);
        ok = certified(cp);
    }
    if (opt.samples > 0 && part.frontier == 0) ok = run_sample_check(qp, part, opt) && ok;
    if (!ok) {
        std::printf("result          FAILED: the partition is not proven complete; nothing written\n");
        return exit_numerical;
    }
    if (!opt.output.empty()) {
        write_partition(opt.output, qp, part);
        std::printf("written         %s\n", opt.output.c_str());
    }
    return 0;
}

// The partition options of generate, verify and plot: --partition, --threads, progress on line.
PartitionOptions partition_options(const std::string& file, int threads, bool quiet,
                                   const std::shared_ptr<SolveProgressLine>& line) {
    PartitionOptions po;
    po.file = file;
    po.threads = threads;
    if (file.empty()) po.progress = solve_progress(quiet, line);
    return po;
}

// partition_of with its progress line (closed when it was drawn).
Partition cli_partition(const LoadedProblem& lp, const std::string& file, int threads, bool quiet) {
    const auto line = std::make_shared<SolveProgressLine>("solve: ");
    const PartitionOptions po = partition_options(file, threads, quiet, line);
    Partition part = partition_of(lp, po);
    if (po.progress) line->close(part.regions.size(), part.seconds);
    return part;
}

// The options of the search for a formulation, as explore and generate take them.
struct SearchCliOptions {
    double time_limit = ExploreOptions{}.solve_time_limit;  // a formulation's solve [s]
    long long max_candidates = 0;                           // the cheapest ones only; 0: all
    std::string scripts;                                    // operator scripts file ("": built-in)
    std::string target = target_name(CodeTarget::CortexM4F);  // whose code the flash counts
};

void add_search_options(CLI::App* sub, SearchCliOptions& o, const std::string& when) {
    sub->add_option("--time-limit", o.time_limit,
                    "seconds of solving a formulation before it counts as too large (default 60)" + when);
    sub->add_option("--max-candidates", o.max_candidates, "try only the N cheapest candidates (default 0: all)");
    sub->add_option("--scripts", o.scripts, "operator scripts to measure fidelity on (JSON; default built-in)");
    sub->add_option("--target", o.target,
                    "cortex-m4f (default), cortex-m0plus or other: whose code the flash budget counts besides the tables");
}

// The explorer's options from the command line (InputError naming a bad value or scripts
// file); the budget, cache and the file's own status are the caller's.
ExploreOptions explore_options(const SearchCliOptions& o, int threads, bool quiet) {
    if (!(o.time_limit > 0) || !std::isfinite(o.time_limit))
        throw OptionError("--time-limit = " + std::to_string(o.time_limit) + ": must be a finite number > 0");
    if (o.max_candidates < 0) throw OptionError("--max-candidates = " + std::to_string(o.max_candidates) + ": must be >= 0");
    ExploreOptions eo;
    eo.threads = threads;
    eo.solve_time_limit = o.time_limit;
    eo.max_candidates = static_cast<std::size_t>(o.max_candidates);
    eo.target = parse_target(o.target);
    if (!o.scripts.empty()) eo.scripts = read_operator_scripts(o.scripts);
    if (!quiet) eo.progress = [](const std::string& l) { std::fprintf(stderr, "  explore: %s\n", l.c_str()); };
    return eo;
}

struct GenerateCliOptions {
    std::string output, prefix = "crane", real = "float", partition;
    std::optional<long long> flash_budget;  // explore within it (crane files)
    bool exact = false;                     // the file's formulation whatever its size
    bool no_symmetry = false;               // full tables even when the problem is odd
    bool strict = false;                    // with a budget: nothing unless a candidate keeps the fit
    SearchCliOptions search;                // when exploring; its time limit also caps the file's own solve
    int threads = 2;
    bool quiet = false;
};

void print_generate_result(const std::string& file, const GenerateResult& r, const GenerateCliOptions& opt) {
    const ControllerInfo& info = r.info;
    const TreeStats& ts = r.tree_stats;
    std::printf("problem         %s (%s)\n", file.c_str(), info.input_hash.c_str());
    if (info.jog) std::printf("alpha           %.9g m/s for dx_max = %g m\n", info.alpha, info.dx_max);
    if (!info.alpha_warning.empty()) std::printf("warning         alpha: %s\n", info.alpha_warning.c_str());
    std::printf("regions         %zu critical regions, %zu first-move laws (%s %.1f s)\n", r.partition.regions.size(),
                r.first_move.laws.size(), opt.partition.empty() ? "solved and certified in" : "read from --partition,",
                r.solve_seconds);
    if (info.mirror_axis >= 0)
        std::printf("symmetry        odd, u0(-theta) = -u0(theta): the tables cover theta[%d] >= 0, mirrored at run time\n",
                    info.mirror_axis);
    std::printf("merged          %zu regions after %zu merges (%zu neighbour pairs tested, %.1f s)", info.merged_regions,
                r.merge.merges, r.merge.pairs_tested, r.merge.seconds);
    if (r.infeasible_pieces > 0) std::printf("; %zu pieces of the box where the QP is infeasible", r.infeasible_pieces);
    std::printf("\n");
    std::printf("tree            %zu nodes, %zu leaves (%zu without a region, %zu forced, %zu of agreeing laws: "
                "gap %.2g <= %.2g), %zu planes; %zu thin parts split out (> %.2g off the leaf's law); depth %d "
                "worst, %.2f mean over the box (%.1f s)\n",
                ts.nodes, ts.leaves, ts.empty_leaves, ts.forced_leaves, ts.agreed_leaves, ts.agree_gap,
                r.tree_options.agree_tol, ts.planes, ts.thin_splits, r.tree_options.thin_tol, ts.depth, ts.mean_depth,
                ts.seconds);
    const CodeBytes code = code_bytes(parse_real(opt.real), static_cast<std::size_t>(info.box.lo.size()),
                                      parse_target(opt.search.target));
    std::printf("flash           %zu bytes on %s: tables %zu (planes %zu, nodes %zu, laws %zu, box %zu; %s, %s indices) "
                "+ code %zu (%s)\n",
                r.bytes.total(), opt.search.target.c_str(), r.bytes.tables(), r.bytes.planes, r.bytes.nodes, r.bytes.laws,
                r.bytes.other, opt.real.c_str(), r.tree.nodes.size() + r.first_move.laws.size() > 0xFFFF ? "32-bit" : "16-bit",
                r.bytes.code, code.basis.c_str());
    std::printf("written        ");
    for (const GeneratedFile& f : r.files) std::printf(" %s", f.name.c_str());
    std::printf(" in %s\n", opt.output.c_str());
}

struct ExploreCliOptions {
    std::string output;
    long long flash_budget = static_cast<long long>(ExploreOptions{}.flash_budget);
    SearchCliOptions search;
    int threads = 2;
    bool quiet = false;
};

// The table, the plot and the chosen crane file into output; their names.
std::vector<std::string> write_exploration(const LoadedProblem& lp, const ExploreResult& res,
                                           const std::string& output) {
    std::vector<GeneratedFile> files = {{"explore.md", explore_markdown(res)},
                                        {"explore.csv", explore_csv(res)},
                                        {"explore.json", explore_json(res)}};
    if (res.chosen >= 0) {
        std::string description;
        const CraneProblem chosen = chosen_problem(lp, res, description);
        files.push_back({"chosen.json", crane_file_text(chosen, description)});
    }
    write_files(output, files);
    std::vector<std::string> names;
    for (const GeneratedFile& f : files) names.push_back(f.name);
    if (explore_plot(res, (std::filesystem::path(output) / "explore.png").string())) names.push_back("explore.png");
    return names;
}

// The flash budget to explore within, or none for the file's own formulation: --flash-budget;
// none for --exact, --partition and generic mpQP files; else 32 KiB if the file's own
// formulation is estimated too large to be explicit.
std::optional<std::size_t> generate_budget(const LoadedProblem& lp, const GenerateCliOptions& opt) {
    if (opt.flash_budget && *opt.flash_budget < 1)
        throw OptionError("--flash-budget = " + std::to_string(*opt.flash_budget) + ": must be >= 1");
    if (opt.flash_budget && opt.exact) throw OptionError("--flash-budget and --exact exclude each other");
    if (opt.flash_budget && opt.no_symmetry)
        throw OptionError("--flash-budget and --no-symmetry exclude each other (the candidates are sized with symmetry)");
    if (opt.flash_budget && !opt.partition.empty())
        throw OptionError("--flash-budget and --partition exclude each other (a partition file is of the file's own formulation)");
    if (opt.flash_budget && !lp.is_crane()) throw OptionError("--flash-budget: " + lp.path + " is not a crane file");
    if (opt.flash_budget) return static_cast<std::size_t>(*opt.flash_budget);
    if (opt.exact || !opt.partition.empty() || !lp.is_crane()) return std::nullopt;
    const SizeEstimate e = estimate_size(lp, ExploreOptions{});
    if (!e.too_large) return std::nullopt;
    std::fprintf(stderr, "  generate: %s as written is too large to be explicit (estimate: %s); finding the "
                         "formulation closest to its MPC within %zu bytes (--exact keeps it as written)\n",
                 lp.path.c_str(), e.describe().c_str(), ExploreOptions{}.flash_budget);
    return ExploreOptions{}.flash_budget;
}

void print_budget_choice(const BudgetedController& b, const std::string& explore_dir) {
    const CandidateResult& c = b.chosen();
    const ExploreResult& e = b.exploration;
    const Fidelity& f = c.fidelity;
    std::size_t fits = 0;
    for (const CandidateResult& r : e.candidates) fits += r.status == CandidateStatus::Generated && r.flash <= e.flash_budget;
    if (c.candidate.as_written()) {
        std::printf("formulation     the file's own: %zu bytes of flash on %s fit the budget of %zu\n", c.flash,
                    target_name(e.target), e.flash_budget);
        std::printf("exploration     %s/explore.md\n", explore_dir.c_str());
        return;
    }
    std::printf("formulation     %s, the closest to the full MPC of %zu candidates within %zu bytes%s: %s\n",
                c.candidate.name.c_str(), fits, e.flash_budget, e.chosen_fits ? "" : " (OUTSIDE THE FIT)",
                c.description.c_str());
    std::printf("fidelity        overshoot gap %.3g m (paper jog %.3g nominal, %.3g with errors), |u - u_full| "
                "max %.3g N, RMS %.3g N, sway while pressed %.3g rad (full MPC %.3g), residual sway %.3g rad (full MPC %.3g)\n",
                f.overshoot_gap, f.jog_gap_nominal, f.jog_gap_errors, f.du_max, f.du_rms, f.sway_jog, e.reference.sway_jog,
                f.residual_sway, e.reference.residual_sway);
    for (const FitBound& fb : candidate_bounds(e, c)) std::printf("fit             %s\n", fb.describe().c_str());
    std::printf("deciding bound  %s\n", deciding_bound(candidate_bounds(e, c)).name.c_str());
    std::printf("exploration     %s/explore.md (table of every candidate)\n", explore_dir.c_str());
}

GenerateOptions generate_options(const GenerateCliOptions& opt, const std::shared_ptr<SolveProgressLine>& line) {
    GenerateOptions go;
    go.partition = partition_options(opt.partition, opt.threads, opt.quiet, line);
    go.prefix = opt.prefix;
    go.real = parse_real(opt.real);
    go.target = parse_target(opt.search.target);
    go.symmetry = !opt.no_symmetry;
    if (!opt.quiet)
        go.stage = [line](const std::string& what) {
            line->end_line();
            std::fprintf(stderr, "  generate: %s\n", what.c_str());
        };
    return go;
}

struct VerifyCliOptions {
    std::optional<unsigned long long> seed;  // of the random points; default: drawn afresh
    std::string partition;
    std::string scripts;  // operator scripts of the closed-loop report ("": built-in)
    long long samples = 100000;
    std::optional<double> tol;
    int threads = 2;
    bool quiet = false;
};

int cmd_verify(const std::string& file, const std::string& dir, const VerifyCliOptions& opt);

// The explorer's best formulation within budget; own_too_large: why the file's own is not tried.
// When no candidate keeps the fit, the closest within the budget is written (unless --strict),
// said so on stderr, and verified: the exit status is verify's.
int generate_within(const std::string& file, const LoadedProblem& lp, std::size_t budget, const std::string& own_too_large,
                    ExploreOptions eo, const GenerateOptions& go, const GenerateCliOptions& opt) {
    eo.flash_budget = budget;
    eo.own_too_large = own_too_large;
    const std::string explore_dir = (std::filesystem::path(opt.output) / "explore").string();
    eo.cache_dir = (std::filesystem::path(explore_dir) / "cache").string();
    const BudgetedController b = generate_within_budget(lp, eo, go, opt.strict);
    for (const std::string& w : b.exploration.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    write_exploration(lp, b.exploration, explore_dir);
    if (!b.fits() || (opt.strict && !b.within_fit()))
        throw NumericalError("generate: " + no_fit_message(lp, b.exploration) + "; the table of every candidate is in " +
                             explore_dir + "/explore.md" + (b.fits() ? " (--strict: nothing written)" : ""));
    write_controller(opt.output, b.generated.files);
    print_budget_choice(b, explore_dir);
    print_generate_result(lp.path, b.generated, opt);
    if (b.within_fit()) return 0;
    std::fprintf(stderr,
                 "warning: ==========================================================================\n"
                 "warning: %s\n"
                 "warning: the controller in %s is that closest candidate (its header says so); it is\n"
                 "warning: verified now, and generate exits 0 only if verify passes (--strict: no controller)\n"
                 "warning: ==========================================================================\n",
                 no_fit_message(lp, b.exploration).c_str(), opt.output.c_str());
    VerifyCliOptions vo;
    vo.samples = 20000;
    vo.threads = opt.threads;
    vo.quiet = opt.quiet;
    vo.scripts = opt.search.scripts;
    std::printf("\n");
    return cmd_verify(file, opt.output, vo);
}

int cmd_generate(const std::string& file, const GenerateCliOptions& opt) {
    check_prefix(opt.prefix);
    const Real real = parse_real(opt.real);  // OptionError before any work
    if (opt.output.empty()) throw OptionError("-o: an output directory is required");
    require_writable("-o", opt.output, true);
    require_threads(opt.threads);
    const OutputClaim claim("-o", opt.output, true, {file, opt.partition, opt.search.scripts});
    const LoadedProblem lp = load_problem(file);
    ExploreOptions eo = explore_options(opt.search, opt.threads, opt.quiet);  // bad values fail before any work
    eo.real = real;  // the budget is of the tables generate writes
    const std::optional<std::size_t> budget = generate_budget(lp, opt);
    const auto line = std::make_shared<SolveProgressLine>("solve: ");
    const GenerateOptions go = generate_options(opt, line);
    if (budget) return generate_within(file, lp, *budget, "", eo, go, opt);
    // A crane file not estimated too large still gets its solve capped: past the cap it is
    // too large after all, and the explorer takes over (--exact waits).
    const bool may_fall_back = lp.is_crane() && !opt.exact && opt.partition.empty();
    GenerateOptions own = go;
    if (may_fall_back) own.partition.time_limit = eo.solve_time_limit;
    try {
        const GenerateResult r = generate_controller(lp, own);
        line->end_line();
        write_controller(opt.output, r.files);
        print_generate_result(file, r, opt);
        return 0;
    } catch (const LimitReached& e) {
        if (!may_fall_back) throw;
        line->end_line();
        std::fprintf(stderr, "  generate: %s as written is too large to be explicit (%s); finding the formulation "
                             "closest to its MPC within %zu bytes (--exact waits for it)\n",
                     file.c_str(), e.what(), ExploreOptions{}.flash_budget);
        return generate_within(file, lp, ExploreOptions{}.flash_budget, e.what(), eo, go, opt);
    }
}

struct PlotCliOptions {
    std::string output, partition, slice = "0,1", at;
    int pixels = 400;
};

std::string slice_title(const std::string& file, const ParamBox& box, const SliceOptions& so) {
    std::ostringstream title;
    title << std::filesystem::path(file).filename().string() << ": u0 on " << box.names[static_cast<std::size_t>(so.x)]
          << " x " << box.names[static_cast<std::size_t>(so.y)] << (box.lo.size() > 2 ? " at" : "");
    for (Eigen::Index i = 0; i < so.at.size(); ++i)
        if (i != so.x && i != so.y) title << " " << box.names[static_cast<std::size_t>(i)] << " = " << so.at(i);
    return title.str();
}

int cmd_plot(const std::string& file, const PlotCliOptions& opt) {
    if (opt.output.empty()) throw OptionError("-o: an output PNG is required");
    require_writable("-o", opt.output, false);
    const OutputClaim claim("-o", opt.output, false, {file, opt.partition});
    const LoadedProblem lp = load_problem(file);
    const MpQP& qp = lp.mpqp;
    SliceOptions so;
    // A PNG of 4000 x 4000 is 16e6 point locations, minutes; beyond that the plot is not the tool.
    if (opt.pixels < 16 || opt.pixels > 4000)
        throw OptionError("--pixels = " + std::to_string(opt.pixels) + ": must satisfy 16 <= pixels <= 4000");
    so.pixels = opt.pixels;
    char rest = 0;
    if (std::sscanf(opt.slice.c_str(), "%d,%d%c", &so.x, &so.y, &rest) != 2)
        throw OptionError("--slice " + opt.slice + ": two comma-separated parameter indices expected, e.g. 0,1");
    so.at = (qp.theta_box.lo + qp.theta_box.hi) / 2;
    if (lp.is_crane()) {
        so.at(3) = solve_alpha(release_problem(lp.crane), lp.crane.dx_max).alpha;
        so.u_min = lp.crane.limits.u_min;
        so.u_max = lp.crane.limits.u_max;
    }
    if (!opt.at.empty()) so.at = parse_theta(opt.at, qp.theta_box);
    const Partition part = cli_partition(lp, opt.partition, 2, true);
    so.title = slice_title(file, qp.theta_box, so);
    const SliceStats st = plot_slice(part, qp.theta_box, so, opt.output);
    std::printf("slice           %s\n", so.title.c_str());
    std::printf("regions         %zu of %zu cross the slice, %zu first-move laws; %zu of %d pixels in no region\n",
                st.regions, part.regions.size(), st.laws, st.infeasible, opt.pixels * opt.pixels);
    std::printf("written         %s\n", opt.output.c_str());
    return 0;
}

struct SimulateOptions {
    std::string output, plant, events, explicit_dir, controllers = "all";
    int threads = 2;
};

// --controller: a comma-separated subset of mpc, explicit, zv (or all), in that order.
std::vector<std::string> parse_controllers(const std::string& text) {
    std::set<std::string> wanted;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) {
        if (item == "all") wanted.insert({"mpc", "explicit", "zv"});
        else if (item == "mpc" || item == "explicit" || item == "zv") wanted.insert(item);
        else throw OptionError("--controller " + text + ": '" + item + "' is not one of mpc, explicit, zv, all");
    }
    std::vector<std::string> out;
    for (const char* c : {"mpc", "explicit", "zv"})
        if (wanted.count(c)) out.push_back(c);
    if (out.empty()) throw OptionError("--controller: empty");
    return out;
}

CraneProblem load_crane(const std::string& path, const char* what) {
    if (detect_problem_kind(path) != ProblemKind::Crane) throw InputError(path + ": " + what + " must be a crane file");
    return load_crane_problem(path);
}

// The controller in dir, refused unless it was generated from file (what names dir in messages).
NativeController load_controller_of(const std::string& file, const std::string& dir, const std::string& what) {
    NativeController c = NativeController::load(dir);
    const std::string hash = file_hash(file);
    if (c.input_hash() != hash)
        throw InputError(what + ": the controller was generated from another file (input hash " + c.input_hash() +
                         ", " + file + " has " + hash + ")");
    return c;
}

// The explicit controller of simulate: --explicit DIR, or generated into OUTPUT/controller.
NativeController simulate_controller(const std::string& file, const SimulateOptions& opt) {
    std::string dir = opt.explicit_dir;
    if (dir.empty()) {
        dir = (std::filesystem::path(opt.output) / "controller").string();
        GenerateCliOptions go;
        go.output = dir;
        go.threads = opt.threads;
        go.quiet = true;
        std::printf("== empcc generate %s -o %s\n", file.c_str(), dir.c_str());
        cmd_generate(file, go);
        std::printf("== simulate\n");
    }
    return load_controller_of(file, dir, "--explicit " + dir);
}

// Counts of the explicit controller's calls and non-zero statuses, shared with its runs.
struct CallCounts {
    std::shared_ptr<std::atomic<long>> flagged = std::make_shared<std::atomic<long>>(0);
    std::shared_ptr<std::atomic<long>> calls = std::make_shared<std::atomic<long>>(0);
    // Per status bit: clamped, no region, non-finite, bad table (ControllerStatus).
    std::shared_ptr<std::array<std::atomic<long>, 4>> by_bit = std::make_shared<std::array<std::atomic<long>, 4>>();

    void count(int status) const {
        if (status != 0) ++*flagged;
        ++*calls;
        for (int b = 0; b < 4; ++b)
            if (status & (1 << b)) ++(*by_bit)[static_cast<std::size_t>(b)];
    }
    // "268 of 1500 calls returned a non-zero status (268 CLAMPED: theta outside the box)".
    std::string describe() const {
        static const char* const names[4] = {"CLAMPED: theta outside the box, answered at its nearest point",
                                             "NO_REGION: no feasible MPC problem, u_safe applied",
                                             "NONFINITE: NaN or Inf in theta, u_safe applied",
                                             "BAD_TABLE: corrupted tables, u_safe applied"};
        std::string s = std::to_string(flagged->load()) + " of " + std::to_string(calls->load()) +
                        " calls returned a non-zero status";
        std::string parts;
        for (std::size_t b = 0; b < 4; ++b)
            if ((*by_bit)[b] > 0) parts += (parts.empty() ? "" : "; ") + std::to_string((*by_bit)[b].load()) + " " + names[b];
        return parts.empty() ? s : s + " (" + parts + ")";
    }
};

// The reduced formulation whose exact solution a controller's tables are (its manifest lists
// it and the config header states its hash), from the bytes the manifest check read, checked
// against the crane file it claims to reduce (the same model, limits, Ts, horizons, weights
// and dx_max); none when the tables solve the input file's own.
std::optional<LoadedProblem> controller_formulation(const NativeController& c, const LoadedProblem& full,
                                                    const std::string& what) {
    const std::string& f = c.formulation_file();
    if (f.empty()) return std::nullopt;
    if (!full.is_crane())
        throw InputError(what + ": the controller solves a reduced formulation of a crane file; " + full.path + " is not one");
    const std::string& text = c.files().at(std::filesystem::path(f).filename().string());
    LoadedProblem lp = crane_problem(f, parse_crane_problem(text, f));
    const std::vector<std::string> differ = kept_fields_differing(full.crane, lp.crane);
    if (!differ.empty())
        throw InputError(what + ": " + f + " is not a reduced formulation of " + full.path + ": " + differ.front() +
                         " (a reduced formulation keeps the file's model, limits, Ts, horizons, weights and dx_max)");
    return lp;
}

// The reduced formulation of simulate's explicit controller, with its own alpha.
struct ReducedFormulation {
    LoadedProblem problem;
    double alpha = 0;
};

// The online MPC rows solve by the KKT-checked dual QP (online_mpc_fast, the same first move
// to ~1e-9 u_max): the exact QP alone takes about 4 minutes per run at c = 50.
std::vector<ControllerSpec> controller_specs(const std::vector<std::string>& names, const MpQP& qp,
                                             const CraneProblem& pb, const std::optional<NativeController>& native,
                                             const std::optional<ReducedFormulation>& reduced, const CallCounts& counts) {
    std::vector<ControllerSpec> specs;
    const std::optional<double> own_alpha = reduced ? std::optional<double>(reduced->alpha) : std::nullopt;
    for (const std::string& n : names) {
        if (n == "mpc") specs.push_back({n, [&qp] { return online_mpc_fast(qp); }, std::nullopt});
        if (n == "mpc" && reduced)
            specs.push_back({"mpc_reduced", [&reduced] { return online_mpc_fast(reduced->problem.mpqp); }, own_alpha});
        if (n == "zv") specs.push_back({n, [&pb] { return zv_controller(pb, pb.mpc.Ts); }, std::nullopt});
        if (n == "explicit")
            specs.push_back({n,
                             [&native, counts] {
                                 return in_the_loop(*native, [counts](int status) { counts.count(status); });
                             },
                             own_alpha});
    }
    return specs;
}

// CSVs, figures and metrics of the runs into opt.output; the figure files' names.
std::vector<std::string> write_simulation(const std::vector<ScenarioRun>& runs, const Plant& plant,
                                          const OperatorScript& script, const CraneProblem& pb, double alpha,
                                          const SimulateOptions& opt, std::string& table) {
    std::filesystem::create_directories(opt.output);
    for (const ScenarioRun& r : runs)
        write_csv(r, plant, script, (std::filesystem::path(opt.output) / (r.controller + ".csv")).string());
    FigureSettings fig;
    fig.title = opt.plant.empty() ? "exact parameters" : "plant " + std::filesystem::path(opt.plant).filename().string();
    fig.limits = pb.limits;
    fig.dx_max = pb.dx_max;
    const std::vector<std::string> figures = write_figures(runs, fig, opt.output);
    table = metrics_markdown(runs, pb.dx_max);
    write_files(opt.output, {{"metrics.md", table}, {"metrics.json", metrics_json(runs, alpha, pb.dx_max)}});
    return figures;
}

void print_simulation(const std::string& file, const CraneProblem& pb, double alpha, const OperatorScript& script,
                      double seconds, const SimulateOptions& opt) {
    std::printf("controller      %s, alpha = %.9g m/s (dx_max = %g m), Ts = %g s\n", file.c_str(), alpha, pb.dx_max,
                pb.mpc.Ts);
    std::printf("plant           nonlinear eq. (1), %s, RK4 at 1 ms, force held over each period\n",
                opt.plant.empty() ? "the controller's parameters" : opt.plant.c_str());
    std::printf("script         ");
    for (const ButtonEvent& e : script.events)
        std::printf(" %g s %s;", e.t, e.direction > 0 ? "forward" : e.direction < 0 ? "backward" : "release");
    std::printf(" end %g s (%.1f s to simulate)\n", script.t_end, seconds);
}

int cmd_simulate(const std::string& file, const SimulateOptions& opt) {
    if (opt.output.empty()) throw OptionError("-o: an output directory is required");
    require_writable("-o", opt.output, true);
    require_threads(opt.threads);
    const std::vector<std::string> names = parse_controllers(opt.controllers);
    const OutputClaim claim("-o", opt.output, true, {file, opt.plant, opt.events});
    const CraneProblem pb = load_crane(file, "FILE");
    const CraneProblem plant_pb = opt.plant.empty() ? pb : load_crane(opt.plant, "--plant");
    const OperatorScript script = opt.events.empty() ? paper_jog_script() : read_operator_script(opt.events);
    const AlphaResult ar = solve_alpha(release_problem(pb), pb.dx_max);
    const double alpha = ar.alpha;
    const MpQP qp = load_problem(file).mpqp;
    std::optional<NativeController> native;
    if (std::count(names.begin(), names.end(), "explicit")) native = simulate_controller(file, opt);
    std::optional<ReducedFormulation> reduced;
    if (native)
        if (std::optional<LoadedProblem> f = controller_formulation(*native, load_problem(file), "--explicit")) {
            const double a = solve_alpha(release_problem(f->crane), f->crane.dx_max).alpha;
            reduced = ReducedFormulation{std::move(*f), a};
        }
    const CallCounts counts;
    const std::vector<ControllerSpec> specs = controller_specs(names, qp, pb, native, reduced, counts);
    const Plant plant = nonlinear_plant(plant_pb.crane);
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<ScenarioRun> runs = run_scenario(specs, plant, script, alpha, pb.mpc.Ts, pb.limits, opt.threads);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::string table;
    const std::vector<std::string> figures = write_simulation(runs, plant, script, pb, alpha, opt, table);
    print_simulation(file, pb, alpha, script, seconds, opt);
    if (!ar.warning.empty()) std::printf("warning         alpha: %s\n", ar.warning.c_str());
    if (native)
        std::printf("explicit        %s_mpc from %s (%s): %s\n", native->prefix().c_str(),
                    opt.explicit_dir.empty() ? "generated here" : opt.explicit_dir.c_str(),
                    native->real().c_str(), counts.describe().c_str());
    if (reduced)
        std::printf("formulation     explicit (and mpc_reduced) solve %s, alpha = %.9g m/s; mpc is the full formulation "
                    "of %s\n", reduced->problem.path.c_str(), reduced->alpha, file.c_str());
    std::printf("\n%s\n", table.c_str());
    std::printf("written        ");
    for (const ScenarioRun& r : runs) std::printf(" %s.csv", r.controller.c_str());
    for (const std::string& f : figures) std::printf(" %s", f.c_str());
    std::printf(" metrics.md metrics.json in %s\n", opt.output.c_str());
    return 0;
}


void print_verify_report(const std::string& file, const std::string& dir, const NativeController& ctl,
                         const Partition& part, const VerifyReport& rep, const VerifyCliOptions& opt,
                         std::uint64_t seed) {
    std::printf("controller      %s: %s_mpc (%s), u0 in [%g, %g]; generated from %s (%s)\n", dir.c_str(),
                ctl.prefix().c_str(), ctl.real().c_str(), ctl.u_min(), ctl.u_max(), file.c_str(),
                ctl.input_hash().c_str());
    std::printf("reference       the exact online QP (CGAL) at every point; facet points from %zu regions (%s); "
                "random points of seed %llu (--seed)\n",
                part.regions.size(), opt.partition.empty() ? "solved here" : opt.partition.c_str(),
                static_cast<unsigned long long>(seed));
    if (opt.tol) std::printf("tolerance       %.3g (--tol)\n", rep.tol);
    else
        std::printf("tolerance       %.3g (%g u_max, %s)\n", rep.tol, Tolerances{}.verify(ctl.real_double()),
                    ctl.real().c_str());
    for (const std::string& m : rep.mismatches) std::printf("mismatch        %s  FAILED\n", m.c_str());
    std::printf("\n%-13s %8s %8s %10s %7s %8s %11s %11s  %s\n", "set", "points", "compared", "infeasible", "clamped",
                "failures", "max |du0|", "99.9% |du0|", "worst theta");
    const auto row = [&rep](const VerifySet& s) {
        std::printf("%-13s %8zu %8zu %10zu %7zu %8zu %11.3g %11.3g  %s%s\n", s.name.c_str(), s.points, s.compared,
                    s.infeasible, s.clamped, s.failures, s.max_error, s.p999_error, join(s.worst_theta).c_str(),
                    s.passed(rep.tol) ? "" : "  FAILED");
    };
    for (const VerifySet& s : rep.sets) row(s);
    row(rep.overall);
    std::printf("\ntime            %.1f s (%d threads)\n", rep.seconds, opt.threads);
    if (!rep.overall.failure.empty())
        std::printf("first failure   %s at theta = (%s)\n", rep.overall.failure.c_str(),
                    join(rep.overall.failure_theta).c_str());
}

// The closed loop of a reduced formulation's controller against the full MPC of the input file.
void print_fidelity(const LoadedProblem& full, const LoadedProblem& reduced, const NativeController& ctl,
                    const VerifyCliOptions& opt) {
    if (!opt.quiet) std::fprintf(stderr, "  verify: closed loop against the full MPC of %s\n", full.path.c_str());
    const double alpha = solve_alpha(release_problem(reduced.crane), reduced.crane.dx_max).alpha;
    const FidelityReport f = fidelity_to_full_mpc(full.crane, reduced.crane, [&ctl] { return in_the_loop(ctl); }, alpha,
                                                  opt.threads, opt.scripts.empty() ? std::vector<NamedScript>{}
                                                                                   : read_operator_scripts(opt.scripts));
    const Fidelity& c = f.controller;
    std::printf("\nfull MPC        %s (online, nonlinear crane): %zu runs, the operator scripts on the "
                "nominal plant and on one with parameter errors\n", full.path.c_str(), f.runs);
    std::printf("overshoot       at most %.3g m from the full MPC's after a release (paper jog: %.3g m nominal, "
                "%.3g m with errors); the full MPC's largest %.3g m\n",
                c.overshoot_gap, c.jog_gap_nominal, c.jog_gap_errors, f.reference.overshoot);
    std::printf("force           |u - u_full| at most %.3g N, RMS %.3g N\n", c.du_max, c.du_rms);
    std::printf("sway            residual %.3g rad (full MPC %.3g), while pressed %.3g rad (full MPC %.3g)\n",
                c.residual_sway, f.reference.residual_sway, c.sway_jog, f.reference.sway_jog);
    std::printf("limits          force exceeded by %.3g N, cart velocity by %.3g m/s (full MPC %.3g N, %.3g m/s; beyond it "
                "on the same run %.3g N, %.3g m/s)\n", c.force_excess, c.velocity_excess, f.reference.force_excess,
                f.reference.velocity_excess, c.force_excess_gap, c.velocity_excess_gap);
    const std::vector<FitBound> bounds = fit_bounds(c, full.crane, f.run_names);
    for (const FitBound& b : bounds) std::printf("fit             %s\n", b.describe().c_str());
    std::printf("deciding bound  %s; %s\n", deciding_bound(bounds).name.c_str(),
                all_kept(bounds) ? "every bound of the fit kept" : "OUTSIDE THE FIT (reported, not a verify failure)");
}

int cmd_verify(const std::string& file, const std::string& dir, const VerifyCliOptions& opt) {
    require_samples(opt.samples, 1);
    require_threads(opt.threads);
    if (opt.tol && !(*opt.tol > 0 && std::isfinite(*opt.tol)))
        throw OptionError("--tol = " + std::to_string(*opt.tol) + ": must be a finite number > 0 (units of u0)");
    const LoadedProblem full = load_problem(file);
    const NativeController ctl = load_controller_of(file, dir, dir);
    const std::optional<LoadedProblem> reduced = controller_formulation(ctl, full, dir);
    if (reduced && !opt.partition.empty())
        throw InputError("--partition: " + dir + " solves the reduced formulation " + reduced->path +
                         "; its partition is solved here");
    const LoadedProblem& lp = reduced ? *reduced : full;
    const Partition part = cli_partition(lp, opt.partition, opt.threads, opt.quiet);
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
    const VerifyReport rep = verify_controller(lp.mpqp, lp.is_crane() ? &lp.crane : nullptr, &part, ctl, vo);
    print_verify_report(lp.path, dir, ctl, part, rep, opt, vo.seed);
    if (!opt.quiet) std::fprintf(stderr, "  verify: generating the controller of %s again\n", lp.path.c_str());
    // The header names the input file (the full one for a reduced formulation's tables).
    const Regeneration regen = compare_with_regenerated(reduced ? crane_problem(full.path, reduced->crane) : full, part, ctl,
                                                        opt.threads);
    if (regen.identical)
        std::printf("regenerated     identical: the files are byte for byte what empcc %s generates from %s%s\n",
                    generator_version, file.c_str(), reduced ? " (the closed-loop account in the header aside, measured below)" : "");
    else
        std::printf("regenerated     differs: %s (not what empcc %s generates from %s; judged by behaviour alone)\n",
                    regen.difference.c_str(), generator_version, file.c_str());
    if (reduced) print_fidelity(full, *reduced, ctl, opt);
    if (!rep.passed()) {
        char what[160];
        std::snprintf(what, sizeof what, " (max |du0| = %.3g, tolerance %.3g; %zu failures; %zu settings differ)",
                      rep.overall.max_error, rep.tol, rep.overall.failures, rep.mismatches.size());
        throw NumericalError("verify: " + dir + " does not match the online QP of " + file + what);
    }
    std::printf("result          passed\n");
    return 0;
}

int cmd_explore(const std::string& file, const ExploreCliOptions& opt) {
    if (opt.output.empty()) throw OptionError("-o: an output directory is required");
    require_writable("-o", opt.output, true);
    if (opt.flash_budget < 1) throw OptionError("--flash-budget = " + std::to_string(opt.flash_budget) + ": must be >= 1");
    require_threads(opt.threads);
    const OutputClaim claim("-o", opt.output, true, {file, opt.search.scripts});
    ExploreOptions eo = explore_options(opt.search, opt.threads, opt.quiet);
    const LoadedProblem lp = load_problem(file);
    eo.flash_budget = static_cast<std::size_t>(opt.flash_budget);
    eo.cache_dir = (std::filesystem::path(opt.output) / "cache").string();
    const ExploreResult res = explore(lp, eo);
    const std::vector<std::string> names = write_exploration(lp, res, opt.output);
    std::printf("%s\n", explore_markdown(res).c_str());
    if (res.chosen >= 0) {
        const CandidateResult& c = res.candidates[static_cast<std::size_t>(res.chosen)];
        std::printf("chosen          %s: %s\n", c.candidate.name.c_str(), c.description.c_str());
        if (res.chosen_fits)
            std::printf("deciding bound  %s\n", deciding_bound(candidate_bounds(res, c)).describe().c_str());
        else
            std::printf("warning         OUTSIDE THE FIT: %s\n", no_fit_message(lp, res).c_str());
    } else
        std::printf("chosen          none: %s\n", no_fit_message(lp, res).c_str());
    std::printf("written        ");
    for (const std::string& n : names) std::printf(" %s", n.c_str());
    std::printf(" in %s\n", opt.output.c_str());
    return res.chosen >= 0 ? 0 : exit_numerical;
}

// Command-line registration: one function per subcommand, all writing into Args.
struct Args {
    std::string file, theta, verify_dir;
    AlphaOptions alpha;
    SolveOptions solve;
    bool no_certificate = false;
    GenerateCliOptions generate;
    PlotCliOptions plot;
    SimulateOptions simulate;
    VerifyCliOptions verify;
    ExploreCliOptions explore;
};

void add_problem_file(CLI::App* sub, Args& a) {
    sub->add_option("FILE", a.file, "crane parameter file or generic mpQP file (JSON)")->required();
}

// --threads and -q, as solve, generate and verify take them.
void add_threads_quiet(CLI::App* sub, int& threads, bool& quiet) {
    sub->add_option("--threads", threads, "worker threads (default 2)");
    sub->add_flag("-q,--quiet", quiet, "no progress on stderr");
}

CLI::App* add_check(CLI::App& app, Args& a) {
    auto* check = app.add_subcommand("check", "validate a crane or mpQP file and print a summary");
    add_problem_file(check, a);
    return check;
}

CLI::App* add_qp(CLI::App& app, Args& a) {
    auto* qp = app.add_subcommand("qp", "solve the QP online at one parameter value (reference solver)");
    add_problem_file(qp, a);
    qp->add_option("--theta", a.theta, "parameter, comma-separated (crane: cart velocity, sway angle, sway rate, w1)")
        ->required();
    return qp;
}

CLI::App* add_alpha(CLI::App& app, Args& a) {
    auto* alpha = app.add_subcommand("alpha", "velocity step alpha from the allowed overshoot dx_max (section IV)");
    alpha->add_option("FILE", a.file, "crane parameter file (JSON)")->required();
    alpha->add_option("--dx-max", a.alpha.dx_max, "allowed stopping overshoot [m] (default: the file's dx_max)");
    alpha->add_flag("--table", a.alpha.table, "print the map dx_max -> alpha for the run-time selection");
    alpha->add_option("--points", a.alpha.points, "rows of --table (default 30)");
    alpha->add_flag("--study", a.alpha.study, "how the modelling choices move alpha");
    alpha->add_flag("--closed-loop", a.alpha.closed_loop,
                    "simulate the paper's jog at alpha on the linear and nonlinear crane (slow at c = 50)");
    return alpha;
}

CLI::App* add_solve(CLI::App& app, Args& a) {
    auto* solve = app.add_subcommand("solve", "explicit solution: every critical region over the parameter box");
    add_problem_file(solve, a);
    solve->add_option("-o,--output", a.solve.output, "write the partition (.json or .bin)");
    solve->add_option("--time-limit", a.solve.time_limit, "stop exploring after this many seconds (incomplete)");
    solve->add_option("--samples", a.solve.samples,
                      "random parameters checked against the reference QP (default 100000; 0 skips)");
    solve->add_flag("--no-certificate", a.no_certificate,
                    "skip the facet-coverage certificate and its repair rounds (then nothing is written)");
    add_threads_quiet(solve, a.solve.threads, a.solve.quiet);
    return solve;
}

CLI::App* add_generate(CLI::App& app, Args& a) {
    auto* generate = app.add_subcommand("generate", "the whole pipeline: alpha, solve, merge, tree, emit the C controller");
    add_problem_file(generate, a);
    GenerateCliOptions& o = a.generate;
    generate->add_option("-o,--output", o.output, "output directory for the C files")->required();
    generate->add_option("--prefix", o.prefix, "C prefix of every symbol and file (default crane)");
    generate->add_option("--real", o.real, "float (default), double, or q31 (int32 fixed point, for cores without an FPU)");
    generate->add_option("--partition", o.partition, "use this partition file (empcc solve -o) instead of solving");
    generate->add_option("--flash-budget", o.flash_budget,
                         "bytes of flash, tables (of the --real type) and code (on --target): the file's own formulation if it "
                         "fits, else the one closest to the full MPC within them (default 32768 when the file's own is "
                         "estimated too large)");
    generate->add_flag("--strict", o.strict,
                       "with a budget: fail (exit 3) when no candidate keeps the fit to the full MPC, instead of writing the closest");
    generate->add_flag("--exact", o.exact, "the file's own formulation, however large");
    generate->add_flag("--no-symmetry", o.no_symmetry,
                       "full tables even when u0(-theta) = -u0(theta) holds (by default half, mirrored at run time)");
    add_search_options(generate, o.search, "; the file's own one included unless --exact");
    add_threads_quiet(generate, o.threads, o.quiet);
    return generate;
}

CLI::App* add_plot(CLI::App& app, Args& a) {
    auto* plot = app.add_subcommand("plot", "draw a 2-D slice of the partition, coloured by u0, to a PNG (gnuplot)");
    add_problem_file(plot, a);
    plot->add_option("-o,--output", a.plot.output, "PNG file")->required();
    plot->add_option("--partition", a.plot.partition, "use this partition file instead of solving");
    plot->add_option("--slice", a.plot.slice, "the two parameters on the axes, e.g. 0,1 (default)");
    plot->add_option("--at", a.plot.at, "all parameters, comma-separated; the axes' entries are ignored "
                                        "(crane default: 0, 0, 0, alpha)");
    plot->add_option("--pixels", a.plot.pixels, "per axis (default 400)");
    return plot;
}

CLI::App* add_simulate(CLI::App& app, Args& a) {
    auto* sim = app.add_subcommand("simulate", "the paper's jog on the nonlinear crane: MPC, explicit C, ZV shaping");
    SimulateOptions& o = a.simulate;
    sim->add_option("FILE", a.file, "crane parameter file of the controller (JSON)")->required();
    sim->add_option("-o,--output", o.output, "output directory: CSV, PNG figures, metrics")->required();
    sim->add_option("--plant", o.plant, "crane file of the simulated plant (default FILE)");
    sim->add_option("--controller", o.controllers, "mpc, explicit, zv or all, comma-separated (default all)");
    sim->add_option("--events", o.events, "operator script (JSON; default: press 1 s, release 7 s, end 15 s)");
    sim->add_option("--explicit", o.explicit_dir, "generated controller directory (default: generated into OUTPUT/controller)");
    sim->add_option("--threads", o.threads, "runs in parallel (default 2)");
    return sim;
}

CLI::App* add_verify(CLI::App& app, Args& a) {
    auto* verify = app.add_subcommand("verify", "compare a generated controller with the online QP (random, facets, jog)");
    VerifyCliOptions& o = a.verify;
    add_problem_file(verify, a);
    verify->add_option("DIR", a.verify_dir, "directory of the generated controller (empcc generate -o)")->required();
    verify->add_option("--samples", o.samples, "random parameters in the box (default 100000)");
    verify->add_option("--seed", o.seed, "seed of the random parameters (default: a fresh one, printed)");
    verify->add_option("--partition", o.partition, "partition file for the facet points instead of solving");
    verify->add_option("--scripts", o.scripts, "operator scripts of the closed-loop report of a reduced formulation (JSON)");
    verify->add_option("--tol", o.tol, "largest |du0| accepted (default 1e-3 u_max float, 1e-6 u_max double)");
    add_threads_quiet(verify, o.threads, o.quiet);
    return verify;
}

CLI::App* add_explore(CLI::App& app, Args& a) {
    auto* ex = app.add_subcommand("explore", "reduced formulations of a crane: size, flash and fidelity to the full MPC");
    ExploreCliOptions& o = a.explore;
    ex->add_option("FILE", a.file, "crane parameter file (JSON)")->required();
    ex->add_option("-o,--output", o.output, "output directory: table (md, csv, json), plot, chosen.json, cache/")->required();
    ex->add_option("--flash-budget", o.flash_budget,
                   "bytes of flash the chosen controller may take: tables and code on --target (default 32768)");
    add_search_options(ex, o.search, "");
    add_threads_quiet(ex, o.threads, o.quiet);
    return ex;
}

// The subcommand parsed into a, run. Library errors propagate to main.
int run(const std::vector<std::pair<CLI::App*, std::string>>& subs, Args& a) {
    a.solve.certificate = !a.no_certificate;
    const auto parsed = [&](const char* name) {
        for (const auto& [sub, n] : subs)
            if (n == name) return bool(*sub);
        return false;
    };
    if (parsed("check")) return cmd_check(a.file);
    if (parsed("qp")) return cmd_qp(a.file, a.theta);
    if (parsed("alpha")) return cmd_alpha(a.file, a.alpha);
    if (parsed("solve")) return cmd_solve(a.file, a.solve);
    if (parsed("generate")) return cmd_generate(a.file, a.generate);
    if (parsed("plot")) return cmd_plot(a.file, a.plot);
    if (parsed("simulate")) return cmd_simulate(a.file, a.simulate);
    if (parsed("verify")) return cmd_verify(a.file, a.verify_dir, a.verify);
    if (parsed("explore")) return cmd_explore(a.file, a.explore);
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"empcc: explicit-MPC compiler for overhead cranes (parametric QP -> C99 controller)"};
    app.require_subcommand(1);
    app.footer("Exit codes: 0 ok, 1 usage error (a bad command line or option value), 2 bad input file, 3 numerical failure.");
    Args a;
    const std::vector<std::pair<CLI::App*, std::string>> subs = {
        {add_check(app, a), "check"},       {add_qp(app, a), "qp"},     {add_alpha(app, a), "alpha"},
        {add_solve(app, a), "solve"},       {add_generate(app, a), "generate"}, {add_plot(app, a), "plot"},
        {add_simulate(app, a), "simulate"}, {add_verify(app, a), "verify"},   {add_explore(app, a), "explore"}};
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : exit_usage;
    }
    try {
        return run(subs, a);
    } catch (const OptionError& e) {
        std::fprintf(stderr, "empcc: error: %s\nRun with --help for more information.\n", e.what());
        return exit_usage;
    } catch (const InputError& e) {
        std::fprintf(stderr, "empcc: error: %s\n", e.what());
        return exit_input;
    } catch (const Infeasible& e) {
        std::fprintf(stderr, "empcc: infeasible: %s\n", e.what());
        return exit_numerical;
    } catch (const NumericalError& e) {
        std::fprintf(stderr, "empcc: numerical failure: %s\n", e.what());
        return exit_numerical;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "empcc: out of memory (the problem or an option asks for more than this machine has)\n");
        return exit_numerical;
    } catch (const std::exception& e) {  // a library's own exception: still a clear line and a failure code
        std::fprintf(stderr, "empcc: internal error: %s\n", e.what());
        return exit_numerical;
    }
}
