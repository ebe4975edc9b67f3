// empcc simulate FILE -o DIR: the paper's jog on the nonlinear crane with the online MPC, the
// explicit C controller and ZV shaping (the runs: tools/simulate.hpp).
#include "cli/commands.hpp"
#include "cli/report.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "tools/simulate.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <sstream>

namespace empcc::cli {

namespace {

struct SimulateArgs {
    std::string file, output, plant, events, explicit_dir, controllers = "all";
    int threads = 2;
    int digits = 9;  // significant digits of the CSV numbers
};

// --controller: a comma-separated subset of mpc, mpc_fixed, explicit, zv, all (what all means and
// which the crane file allows: resolve_controllers).
std::vector<std::string> parse_controllers(const std::string& text) {
    const std::set<std::string> known = {"all", "mpc", "mpc_fixed", "explicit", "zv"};
    std::vector<std::string> out;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) {
        if (!known.count(item))
            throw OptionError("--controller " + text + ": '" + item +
                              "' is not one of mpc, mpc_fixed, explicit, zv, all");
        out.push_back(item);
    }
    if (out.empty()) throw OptionError("--controller: empty");
    return out;
}

// The explicit controller's directory: --explicit DIR, or one generated (library) into OUTPUT/controller.
std::string controller_dir(const SimulateArgs& opt) {
    if (!opt.explicit_dir.empty()) return opt.explicit_dir;
    GenerateCliOptions go;
    go.output = (std::filesystem::path(opt.output) / "controller").string();
    go.threads = opt.threads;
    go.quiet = true;
    std::printf("== empcc generate %s -o %s\n", opt.file.c_str(), go.output.c_str());
    require_writable("-o", go.output, true);
    const OutputClaim claim("-o", go.output, true, {opt.file, "", ""});
    const LoadedProblem lp = load_problem(opt.file);
    const auto line = std::make_shared<SolveProgressLine>("solve: ");
    write_generated(lp, generate_auto(lp, generate_auto_options(lp, go, line)), go);
    std::printf("== simulate\n");
    return go.output;
}

// CSVs, figures and metrics of the runs into opt.output; the figure files' names.
std::vector<std::string> write_simulation(const SimulationSetup& s, const Simulation& sim, const SimulateArgs& opt,
                                          std::string& table) {
    std::filesystem::create_directories(opt.output);
    for (const ScenarioRun& r : sim.runs)
        write_csv(r, sim.plant, s.script, (std::filesystem::path(opt.output) / (r.controller + ".csv")).string(),
                  opt.digits);
    FigureSettings fig;
    fig.title =
        opt.plant.empty() ? "exact parameters" : "plant " + std::filesystem::path(opt.plant).filename().string();
    fig.limits = s.problem.limits;
    fig.dx_max = s.problem.dx_max;
    const std::vector<std::string> figures = write_figures(sim.runs, fig, opt.output);
    table = metrics_markdown(sim.runs, s.problem.dx_max);
    write_files(opt.output,
                {{"metrics.md", table}, {"metrics.json", metrics_json(sim.runs, s.alpha.alpha, s.problem.dx_max)}});
    return figures;
}

// The hoisting run's plant, hoist commands and alpha(l).
void print_hoisting(const SimulationSetup& s, const SimulateArgs& opt) {
    const HoistSettings& h = *s.plant_problem.hoist;
    const AlphaSchedule& a = *s.alpha_schedule;
    std::printf(
        "plant           nonlinear crane with its hoist (design.md 1), %s, rope from %g m in [%g, %g] m, "
        "%g m/s, %g m/s^2; RK4 at 1 ms, force held over each period\n",
        opt.plant.empty() ? "the controller's parameters" : opt.plant.c_str(),
        s.script.initial_rope.value_or(s.plant_problem.crane.l), h.l_min, h.l_max, h.v_max, h.a_max);
    std::printf("hoist          ");
    for (const HoistEvent& e : s.script.hoist)
        std::printf(" %g s %s;", e.t, e.direction > 0 ? "down" : e.direction < 0 ? "up" : "stop");
    std::printf("%s\n", s.script.hoist.empty() ? " no commands" : "");
    std::printf(
        "alpha(l)        %.9g m/s at %g m .. %.9g m/s at %g m (bracketing roots of (19) at %zu lengths, "
        "interpolated); mpc re-formed at l(t), mpc_fixed at %g m, zv scheduled on l(t)\n",
        a.alpha.front(), a.l.front(), a.alpha.back(), a.l.back(), a.l.size(), s.problem.crane.l);
    if (!a.short_horizon.empty())
        std::printf(
            "warning         alpha(l): from l = %g m on the predicted overshoot peaks at the horizon's last "
            "step: mpc.p may be too short for the longer ropes, and alpha too large there\n",
            a.short_horizon.front());
}

void print_simulation(const SimulationSetup& s, const Simulation& sim, const SimulateArgs& opt) {
    const CraneProblem& pb = s.problem;
    std::printf("controller      %s, alpha = %.9g m/s (dx_max = %g m), Ts = %g s\n", opt.file.c_str(), s.alpha.alpha,
                pb.dx_max, pb.mpc.Ts);
    if (s.hoisting())
        print_hoisting(s, opt);
    else
        std::printf("plant           nonlinear eq. (1), %s, RK4 at 1 ms, force held over each period\n",
                    opt.plant.empty() ? "the controller's parameters" : opt.plant.c_str());
    std::printf("script         ");
    for (const ButtonEvent& e : s.script.events)
        std::printf(" %g s %s;", e.t, e.direction > 0 ? "forward" : e.direction < 0 ? "backward" : "release");
    std::printf(" end %g s (%.1f s to simulate)\n", s.script.t_end, sim.seconds);
    if (!s.alpha.warning.empty()) std::printf("warning         alpha: %s\n", s.alpha.warning.c_str());
    if (sim.native)
        std::printf("explicit        %s_mpc from %s (%s): %s\n", sim.native->prefix().c_str(),
                    opt.explicit_dir.empty() ? "generated here" : opt.explicit_dir.c_str(), sim.native->real().c_str(),
                    sim.counts.describe().c_str());
    for (const auto& [name, count] : sim.infeasible)
        if (*count > 0)
            std::printf(
                "infeasible      %s: %ld samples without a feasible QP, U_SAFE (%g N) applied as the generated "
                "controller does\n",
                name.c_str(), count->load(), safe_force(pb.limits));
    if (sim.reduced)
        std::printf(
            "formulation     explicit (and mpc_reduced) solve %s, alpha = %.9g m/s; mpc is the full formulation "
            "of %s\n",
            sim.reduced->problem.path.c_str(), sim.reduced->alpha, opt.file.c_str());
}

int cmd_simulate(const SimulateArgs& opt) {
    if (opt.output.empty()) throw OptionError("-o: an output directory is required");
    require_writable("-o", opt.output, true);
    require_threads(opt.threads);
    if (opt.digits < 6 || opt.digits > 17)
        throw OptionError("--digits = " + std::to_string(opt.digits) + ": must satisfy 6 <= digits <= 17");
    const std::vector<std::string> names = parse_controllers(opt.controllers);
    const OutputClaim claim("-o", opt.output, true, {opt.file, opt.plant, opt.events});
    const SimulationSetup setup = prepare_simulation({opt.file, opt.plant, opt.events, names, opt.threads});
    const std::string dir = setup.wants_explicit() ? controller_dir(opt) : "";
    const Simulation sim = run_simulation(setup, dir, "--explicit " + dir);
    std::string table;
    const std::vector<std::string> figures = write_simulation(setup, sim, opt, table);
    print_simulation(setup, sim, opt);
    std::printf("\n%s\n", table.c_str());
    std::printf("written        ");
    for (const ScenarioRun& r : sim.runs) std::printf(" %s.csv", r.controller.c_str());
    for (const std::string& f : figures) std::printf(" %s", f.c_str());
    std::printf(" metrics.md metrics.json in %s\n", opt.output.c_str());
    return 0;
}

}  // namespace

Command add_simulate(CLI::App& app) {
    auto o = std::make_shared<SimulateArgs>();
    auto* sim = app.add_subcommand("simulate", "the paper's jog on the nonlinear crane: MPC, explicit C, ZV shaping");
    sim->add_option("FILE", o->file, "crane parameter file of the controller (JSON)")->required();
    sim->add_option("-o,--output", o->output, "output directory: CSV, PNG figures, metrics")->required();
    sim->add_option("--plant", o->plant, "crane file of the simulated plant (default FILE)");
    sim->add_option("--controller", o->controllers,
                    "mpc, mpc_fixed (hoist files), explicit, zv or all, comma-separated (default all)");
    sim->add_option("--events", o->events, "operator script (JSON; default: press 1 s, release 7 s, end 15 s)");
    sim->add_option("--explicit", o->explicit_dir,
                    "generated controller directory (default: generated into OUTPUT/controller)");
    sim->add_option("--threads", o->threads, "runs in parallel (default 2)");
    sim->add_option("--digits", o->digits,
                    "significant digits of the CSV numbers but t (default 9; 17 writes every double exactly)");
    return {sim, [o] { return cmd_simulate(*o); }};
}

}  // namespace empcc::cli
