// How closely a controller behaves like the full MPC: both run every built-in script on both
// plants (scripts.hpp), and the runs are compared pairwise.
#pragma once
#include "explore/scripts.hpp"

#include <functional>
#include <string>
#include <vector>

namespace empcc {

// The closed-loop runs of one controller: runs[p * scripts.size() + s] is script s on plant p.
struct RunSet {
    std::vector<NamedScript> scripts;
    std::vector<NamedPlant> plants;
    std::vector<ScenarioRun> runs;
    double alpha = 0;  // the controller's own jog step (its formulation's alpha)
};

// A controller (made afresh for each run) at jog step alpha on every script and plant; pb gives
// the period and the limits the runs are measured against.
RunSet run_closed_loops(const CraneProblem& pb, const std::function<Controller()>& make, double alpha,
                        const std::vector<NamedScript>& scripts, const std::vector<NamedPlant>& plants, int threads);

// The online MPC of pb (its own formulation, alpha from its own QP) on every script and plant.
// As its explicit controller, theta is clamped into pb's box first: a candidate's controller
// leaves its box's law at the box's faces (the full formulation's reference is not clamped).
enum class BoxClamp { None, Clamp };
RunSet run_online_mpc(const CraneProblem& pb, const std::vector<NamedScript>& scripts,
                      const std::vector<NamedPlant>& plants, int threads, BoxClamp clamp);

// Figures of one controller, and how they differ from the reference's. Worst cases over all
// runs unless said.
struct Fidelity {
    double overshoot_gap = 0;     // max |overshoot - reference overshoot| over the releases [m]
    double overshoot = 0;         // max overshoot after a release [m]
    double du_max = 0, du_rms = 0;  // |u - u_ref| over every sample of every run [N]
    double steady_shortfall = 0;  // long run, nominal plant: 1 - payload velocity / alpha in the
                                  // last two seconds before the release (mean)
    double sway_jog = 0;          // max |sway angle| while the button is pressed [rad]
    double residual_sway = 0;     // max |sway angle| over the last 5 s of each run [rad]
    double t95 = 0;               // jog on the nominal plant: press to 95% of alpha [s] (NaN: never)
    double force_excess = 0, velocity_excess = 0;  // beyond the limits (must be 0) [N], [m/s]
    // Beyond the full MPC's own excess on the same run (which model errors can make non-zero);
    // the explorer requires 0 (up to rounding) [N], [m/s].
    double force_excess_gap = 0, velocity_excess_gap = 0;
    // The paper jog's overshoot gap on the nominal plant and on the plant with errors [m].
    double jog_gap_nominal = 0, jog_gap_errors = 0;
};

// The figures of a run set alone (overshoot_gap and du are 0).
Fidelity figures_of(const RunSet& runs);

// The candidate's figures, with the gaps and force differences against the reference.
Fidelity compare_runs(const RunSet& candidate, const RunSet& reference);

// A controller of a reduced formulation (made afresh per run, at its jog step alpha) against
// the online MPC of the full formulation, on every script (empty: the built-in ones) and
// plant of full.
struct FidelityReport {
    Fidelity controller;  // with the gaps to the reference
    Fidelity reference;   // the full MPC's own figures
    std::size_t runs = 0;
};
FidelityReport fidelity_to_full_mpc(const CraneProblem& full, const CraneProblem& formulation,
                                    const std::function<Controller()>& make, double alpha, int threads,
                                    const std::vector<NamedScript>& scripts = {});

}  // namespace empcc
