// empcc alpha FILE: the velocity step alpha from the allowed overshoot dx_max (section IV).
#include "cli/commands.hpp"
#include "cli/report.hpp"
#include "core/error.hpp"

#include <memory>

namespace empcc::cli {

namespace {

struct AlphaArgs {
    std::string file;
    std::optional<double> dx_max;  // default: the file's
    bool table = false, study = false, closed_loop = false;
    int points = 30;
};

AlphaResult alpha_of(const ReleaseProblem& rp, double dx_max, bool from_option) {
    try {
        return solve_alpha(rp, dx_max);
    } catch (const InputError& e) {  // dx_max out of the reachable range
        if (from_option) throw OptionError(std::string("--dx-max: ") + e.what());
        throw;
    }
}

int cmd_alpha(const AlphaArgs& opt) {
    if (detect_problem_kind(opt.file) != ProblemKind::Crane)
        throw InputError(opt.file + ": alpha needs a crane file (the release state is a crane state)");
    if (opt.points < 2) throw OptionError("--points = " + std::to_string(opt.points) + ": must be >= 2");
    const CraneProblem pb = load_crane_problem(opt.file);
    const double dx_max = opt.dx_max.value_or(pb.dx_max);
    const ReleaseProblem rp = release_problem(pb);
    const AlphaResult r = alpha_of(rp, dx_max, opt.dx_max.has_value());
    print_alpha_result(pb, rp, r, dx_max, opt.dx_max.has_value());
    if (opt.table) print_alpha_table(rp, opt.points);
    if (opt.study) print_study(pb, dx_max);
    if (opt.closed_loop) print_closed_loop(pb, rp, r.alpha);
    return 0;
}

}  // namespace

Command add_alpha(CLI::App& app) {
    auto a = std::make_shared<AlphaArgs>();
    auto* alpha = app.add_subcommand("alpha", "velocity step alpha from the allowed overshoot dx_max (section IV)");
    alpha->add_option("FILE", a->file, "crane parameter file (JSON)")->required();
    alpha->add_option("--dx-max", a->dx_max, "allowed stopping overshoot [m] (default: the file's dx_max)");
    alpha->add_flag("--table", a->table, "print the map dx_max -> alpha for the run-time selection");
    alpha->add_option("--points", a->points, "rows of --table (default 30)");
    alpha->add_flag("--study", a->study, "how the modelling choices move alpha");
    alpha->add_flag("--closed-loop", a->closed_loop,
                    "simulate the paper's jog at alpha on the linear and nonlinear crane (slow at c = 50)");
    return {alpha, [a] { return cmd_alpha(*a); }};
}

}  // namespace empcc::cli
