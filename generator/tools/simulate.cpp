#include "tools/simulate.hpp"

#include "core/error.hpp"
#include "crane/zv.hpp"
#include "family/rope_range.hpp"
#include "tools/controller_trust.hpp"

#include <algorithm>
#include <chrono>

namespace empcc {

namespace {

CraneProblem load_crane(const std::string& path, const char* what) {
    if (detect_problem_kind(path) != ProblemKind::Crane) throw InputError(path + ": " + what + " must be a crane file");
    return load_crane_problem(path);
}

// The generated family in the loop: scheduled on the measured rope length, jogging at its own
// alpha(l) (<prefix>_mpc_alpha).
ControllerSpec family_spec(const Simulation& sim) {
    const CallCounts counts = sim.counts;
    const NativeController& c = *sim.native;
    return {"explicit",
            {},
            std::nullopt,
            [&c, counts] { return rope_in_the_loop(c, [counts](int status) { counts.count(status); }); },
            [&c](double l) { return c.alpha_at(l); }};
}

// The runs on a hoisting plant. The jog step of the controllers scheduled on the rope is alpha(l)
// of the file at the measured length; mpc_fixed, blind to the rope, jogs at the alpha of its own
// length, as the file's controller does today.
std::vector<ControllerSpec> hoisting_specs(const SimulationSetup& s, const Simulation& sim) {
    const AlphaAt alpha = [schedule = *s.alpha_schedule](double l) { return schedule.at(l); };
    std::vector<ControllerSpec> specs;
    for (const std::string& n : s.inputs.controllers) {
        const auto bad = sim.infeasible.count(n) ? sim.infeasible.at(n) : nullptr;
        specs.push_back(n == "explicit" ? family_spec(sim) : hoisting_reference(n, s.problem, alpha, bad));
    }
    return specs;
}

std::vector<ControllerSpec> controller_specs(const SimulationSetup& s, const Simulation& sim) {
    if (s.hoisting()) return hoisting_specs(s, sim);
    std::vector<ControllerSpec> specs;
    const auto& reduced = sim.reduced;
    const std::optional<double> own_alpha = reduced ? std::optional<double>(reduced->alpha) : std::nullopt;
    const CallCounts counts = sim.counts;
    for (const std::string& n : s.inputs.controllers) {
        const Limits& lim = s.problem.limits;
        if (n == "mpc")
            specs.push_back({n,
                             [&s, &sim, lim] { return or_safe(online_mpc_fast(s.qp), lim, sim.infeasible.at("mpc")); },
                             std::nullopt});
        if (n == "mpc" && reduced)
            specs.push_back({"mpc_reduced",
                             [&reduced, &sim, lim] {
                                 return or_safe(online_mpc_fast(reduced->problem.mpqp), lim,
                                                sim.infeasible.at("mpc_reduced"));
                             },
                             own_alpha});
        if (n == "zv") specs.push_back({n, [&s] { return zv_controller(s.problem, s.problem.mpc.Ts); }, std::nullopt});
        if (n == "explicit" && sim.native->family()) specs.push_back(family_spec(sim));
        if (n == "explicit" && !sim.native->family())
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

std::vector<std::string> resolve_controllers(const std::vector<std::string>& wanted, const SimulationSetup& s) {
    const bool all = std::count(wanted.begin(), wanted.end(), "all") > 0;
    std::vector<std::string> out;
    for (const char* c : {"mpc", "mpc_fixed", "explicit", "zv"}) {
        const bool named = std::count(wanted.begin(), wanted.end(), c) > 0;
        const bool allowed = s.hoisting() || std::string(c) != "mpc_fixed";
        if (all ? allowed : named) out.push_back(c);
    }
    if (std::count(out.begin(), out.end(), "mpc_fixed") && !s.hoisting())
        throw OptionError(
            "--controller mpc_fixed: the MPC frozen at the file's rope length is a reference for runs "
            "while hoisting, and " +
            s.plant_problem.source + " has no \"hoist\" section (on a constant rope it is mpc)");
    if (out.empty()) throw OptionError("--controller: empty");
    return out;
}

SimulationSetup prepare_simulation(const SimulationInputs& inputs) {
    SimulationSetup s;
    s.inputs = inputs;
    s.problem = load_crane(inputs.file, "FILE");
    s.plant_problem = inputs.plant.empty() ? s.problem : load_crane(inputs.plant, "--plant");
    s.script = inputs.events.empty() ? paper_jog_script() : read_operator_script(inputs.events);
    check_hoist_events(s.script, s.plant_problem);
    s.inputs.controllers = resolve_controllers(inputs.controllers, s);
    s.alpha = solve_alpha(release_problem(s.problem), s.problem.dx_max);
    s.qp = load_problem(inputs.file).mpqp;
    if (s.hoisting()) {
        const HoistSettings& h = *s.plant_problem.hoist;
        s.alpha_schedule = alpha_schedule(s.problem, {h.l_min, h.l_max}, inputs.threads);
    }
    return s;
}

void load_explicit(const SimulationSetup& setup, Simulation& sim, const std::string& explicit_dir,
                   const std::string& what) {
    TrustedController t = load_controller_for(load_problem(setup.inputs.file), explicit_dir, what);
    sim.native = std::move(t.controller);
    if (t.formulation) {
        const double a = solve_alpha(release_problem(t.formulation->crane), t.formulation->crane.dx_max).alpha;
        sim.reduced = ReducedFormulation{std::move(*t.formulation), a};
    }
}

Simulation run_simulation(const SimulationSetup& setup, const std::string& explicit_dir, const std::string& what) {
    Simulation sim;
    if (setup.wants_explicit()) load_explicit(setup, sim, explicit_dir, what);
    for (const char* n : {"mpc", "mpc_fixed", "mpc_reduced"})
        sim.infeasible[n] = std::make_shared<std::atomic<long>>(0);
    const std::vector<ControllerSpec> specs = controller_specs(setup, sim);
    sim.plant = setup.hoisting() ? ScenarioPlant(hoisting_plant(setup.plant_problem, setup.script))
                                 : ScenarioPlant(nonlinear_plant(setup.plant_problem.crane));
    const auto t0 = std::chrono::steady_clock::now();
    const CraneProblem& pb = setup.problem;
    sim.runs =
        run_scenario(specs, sim.plant, setup.script, setup.alpha.alpha, pb.mpc.Ts, pb.limits, setup.inputs.threads);
    sim.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return sim;
}

}  // namespace empcc
