// How closely a controller behaves like the full MPC: both run every built-in script on both
// plants (scripts.hpp), and the runs are compared pairwise.
#pragma once
#include "explore/scripts.hpp"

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

// The online MPC of pb (its own formulation, alpha from its own QP) on every script and plant.
RunSet run_online_mpc(const CraneProblem& pb, const std::vector<NamedScript>& scripts,
                      const std::vector<NamedPlant>& plants, int threads);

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
};

// The figures of a run set alone (overshoot_gap and du are 0).
Fidelity figures_of(const RunSet& runs);

// The candidate's figures, with the gaps and force differences against the reference.
Fidelity compare_runs(const RunSet& candidate, const RunSet& reference);

}  // namespace empcc
