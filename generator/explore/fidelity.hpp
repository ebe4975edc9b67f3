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
    double overshoot_gap = 0;  // max |overshoot - reference overshoot| over the releases [m]
    double overshoot = 0;  // max overshoot after a release [m]
    double du_max = 0, du_rms = 0;  // |u - u_ref| over every sample of every run [N]
    double steady_shortfall = 0;  // long run, nominal plant: 1 - payload velocity / alpha in the
        // last two seconds before the release (mean)
    double sway_jog = 0;  // max |sway angle| while the button is pressed [rad]
    double residual_sway = 0;  // max |sway angle| over the last 5 s of each run [rad]
    double t95 = 0;  // jog on the nominal plant: press to 95% of alpha [s] (NaN: never)
    double force_excess = 0, velocity_excess = 0;  // beyond the limits (must be 0) [N], [m/s]
    // Beyond the full MPC's own excess on the same run (which model errors can make non-zero);
    // the explorer requires 0 (up to rounding) [N], [m/s].
    double force_excess_gap = 0, velocity_excess_gap = 0;
    // The paper jog's overshoot gap on the nominal plant and on the plant with errors [m].
    double jog_gap_nominal = 0, jog_gap_errors = 0;
    // The run (index into the run set, plant-major) of the largest overshoot gap, and the run
    // where the sway while pressed comes closest to its bound (fit_bounds) with both controllers'
    // sway there [rad]; -1: no run.
    double overshoot_gap_run = -1, sway_run = -1, sway_pressed_at = 0, sway_pressed_ref_at = 0;
};

// What "behaves like the full MPC" means: the bounds a reduced formulation's closed loop keeps
// on every run against the full MPC's on the same run. One definition: the explorer's fit, the
// header and verify state them.
struct FitPolicy {
    // Sway while a button is pressed: at most 1.25 times the full MPC's plus 0.25 deg. The factor
    // is how much more swing an operator accepts from a controller that is to drive like the
    // full MPC (a third more is visible on the hook); the absolute part keeps a run where the full
    // MPC barely sways (a short tap) from demanding an exact match: 0.25 deg is 26 mm of hook
    // offset on a 6 m rope.
    double sway_factor = 1.25;
    double sway_abs = 0.25 * 3.14159265358979323846 / 180;  // [rad]
    // Overshoot after a release: within 7.5 % of dx_max of the full MPC's (0.03 m of a 0.4 m
    // dx_max): the operator stops by dx_max, and parameter errors alone move the full MPC's stop
    // by about as much (the paper crane: 0.02 m of 0.5 m between its plants).
    double overshoot_fraction = 0.075;
    // Force and cart velocity beyond the full MPC's own excess on the same run: at most 0.5 % of
    // the limit. A float controller clamps theta at a box face that may equal the limit, and the
    // nonlinear plant passes a limit between samples by as much; a drive holds its current and
    // speed limits to 1-2 % itself.
    double limit_fraction = 0.005;
};

// One bound of the fit: the figure, the bound it must keep, and the run it is worst on.
struct FitBound {
    std::string name;  // "overshoot", "sway while pressed", "force excess", "velocity excess"
    double value = 0, bound = 0;
    std::string run;  // "errors/reversal"; "" for all runs
    std::string unit;
    std::string basis;  // how the bound is made ("1.25 x the full MPC's 0.047 rad + 0.25 deg")
    double ratio() const { return bound > 0 ? value / bound : (value > 0 ? 1e300 : 0); }
    bool kept() const { return value <= bound; }
    std::string describe() const;  // "sway while pressed (errors/reversal): 0.061 rad, bound 0.063 rad (...)"
};

// The bounds of f (a candidate's figures against the reference) for crane pb; run_names of the
// run set ("nominal/jog", ...).
std::vector<FitBound> fit_bounds(const Fidelity& f, const CraneProblem& pb, const std::vector<std::string>& run_names,
                                 const FitPolicy& policy = {});
// The bound closest to (or furthest past) its limit: the one that decides.
FitBound deciding_bound(const std::vector<FitBound>& bounds);
bool all_kept(const std::vector<FitBound>& bounds);

// "nominal/jog", ... for a run set (plant-major, as RunSet::runs).
std::vector<std::string> run_names(const RunSet& runs);

// The figures of a run set alone (overshoot_gap and du are 0).
Fidelity figures_of(const RunSet& runs);

// The candidate's figures, with the gaps and force differences against the reference.
Fidelity compare_runs(const RunSet& candidate, const RunSet& reference);

// A controller of a reduced formulation (made afresh per run, at its jog step alpha) against
// the online MPC of the full formulation, on every script (empty: the built-in ones) and
// plant of full.
struct FidelityReport {
    Fidelity controller;  // with the gaps to the reference
    Fidelity reference;  // the full MPC's own figures
    std::size_t runs = 0;
    std::vector<std::string> run_names;
};
FidelityReport fidelity_to_full_mpc(const CraneProblem& full, const CraneProblem& formulation,
                                    const std::function<Controller()>& make, double alpha, int threads,
                                    const std::vector<NamedScript>& scripts = {});

}  // namespace empcc
