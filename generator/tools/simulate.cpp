#include "tools/simulate.hpp"

#include "core/error.hpp"
#include "crane/zv.hpp"
#include "tools/controller_trust.hpp"

#include <algorithm>
#include <chrono>

namespace empcc {

namespace {

CraneProblem load_crane(const std::string& path, const char* what) {
    if (detect_problem_kind(path) != ProblemKind::Crane) throw InputError(path + ": " + what + " must be a crane file");
    return load_crane_problem(path);
}

std::vector<ControllerSpec> controller_specs(const SimulationSetup& s, const Simulation& sim) {
    std::vector<ControllerSpec> specs;
    const auto& reduced = sim.reduced;
    const std::optional<double> own_alpha = reduced ? std::optional<double>(reduced->alpha) : std::nullopt;
    const CallCounts counts = sim.counts;
    for (const std::string& n : s.inputs.controllers) {
        if (n == "mpc") specs.push_back({n, [&s] { return online_mpc_fast(s.qp); }, std::nullopt});
        if (n == "mpc" && reduced)
            specs.push_back({"mpc_reduced", [&reduced] { return online_mpc_fast(reduced->problem.mpqp); }, own_alpha});
        if (n == "zv") specs.push_back({n, [&s] { return zv_controller(s.problem, s.problem.mpc.Ts); }, std::nullopt});
        if (n == "explicit")
            specs.push_back(
                {n, [&sim, counts] { return in_the_loop(*sim.native, [counts](int status) { counts.count(status); }); },
                 own_alpha});
    }
    return specs;
}

}  // namespace

const char* status_name(int bit) {
    static const char* const names[4] = {"CLAMPED: theta outside the box, answered at its nearest point",
                                         "NO_REGION: no feasible MPC problem, u_safe applied",
                                         "NONFINITE: NaN or Inf in theta, u_safe applied",
                                         "BAD_TABLE: corrupted tables, u_safe applied"};
    return bit >= 0 && bit < 4 ? names[bit] : "unknown status bit";
}

void CallCounts::count(int status) const {
    if (status != 0) ++*flagged;
    ++*calls;
    for (int b = 0; b < 4; ++b)
        if (status & (1 << b)) ++(*by_bit)[static_cast<std::size_t>(b)];
}

std::string CallCounts::describe() const {
    std::string s =
        std::to_string(flagged->load()) + " of " + std::to_string(calls->load()) + " calls returned a non-zero status";
    std::string parts;
    for (std::size_t b = 0; b < 4; ++b)
        if ((*by_bit)[b] > 0)
            parts += (parts.empty() ? "" : "; ") + std::to_string((*by_bit)[b].load()) + " " + status_name(int(b));
    return parts.empty() ? s : s + " (" + parts + ")";
}

bool SimulationSetup::wants_explicit() const {
    return std::count(inputs.controllers.begin(), inputs.controllers.end(), "explicit") > 0;
}

SimulationSetup prepare_simulation(const SimulationInputs& inputs) {
    SimulationSetup s;
    s.inputs = inputs;
    s.problem = load_crane(inputs.file, "FILE");
    s.plant_problem = inputs.plant.empty() ? s.problem : load_crane(inputs.plant, "--plant");
    s.script = inputs.events.empty() ? paper_jog_script() : read_operator_script(inputs.events);
    refuse_hoist_events(s.script, s.plant_problem, "simulate");
    s.alpha = solve_alpha(release_problem(s.problem), s.problem.dx_max);
    s.qp = load_problem(inputs.file).mpqp;
    return s;
}

Simulation run_simulation(const SimulationSetup& setup, const std::string& explicit_dir, const std::string& what) {
    Simulation sim;
    if (setup.wants_explicit()) {
        TrustedController t = load_controller_for(load_problem(setup.inputs.file), explicit_dir, what);
        sim.native = std::move(t.controller);
        if (t.formulation) {
            const double a = solve_alpha(release_problem(t.formulation->crane), t.formulation->crane.dx_max).alpha;
            sim.reduced = ReducedFormulation{std::move(*t.formulation), a};
        }
    }
    const std::vector<ControllerSpec> specs = controller_specs(setup, sim);
    sim.plant = nonlinear_plant(setup.plant_problem.crane);
    const auto t0 = std::chrono::steady_clock::now();
    const CraneProblem& pb = setup.problem;
    sim.runs =
        run_scenario(specs, sim.plant, setup.script, setup.alpha.alpha, pb.mpc.Ts, pb.limits, setup.inputs.threads);
    sim.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return sim;
}

}  // namespace empcc
