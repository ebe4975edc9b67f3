// Operator scenarios of section V: button scripts, closed-loop runs of several controllers on
// one plant, the metrics the paper discusses, CSV time series and the figures 2-13.
#pragma once
#include "crane/crane_file.hpp"
#include "crane/hoist.hpp"
#include "crane/sim.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace empcc {

// The jog button: +1 forward, -1 backward, 0 released, from time t on.
struct ButtonEvent {
    double t = 0;
    int direction = 0;
};

// The hoist lever: +1 down (lengthens the rope at v_max), -1 up, 0 stop, from time t on.
struct HoistEvent {
    double t = 0;
    int direction = 0;
    std::string where;  // the event in its file ("jog.json: events[2]"), for messages
};

struct OperatorScript {
    std::vector<ButtonEvent> events;  // strictly increasing times
    double t_end = 0;
    // The sway angle at t = 0 (a load picked up off-centre swings from the start) [rad]; the
    // crane is otherwise at rest.
    double initial_sway = 0;
    std::vector<HoistEvent> hoist{};  // strictly increasing times, interleaved with the buttons'
    // The rope length at t = 0 [m] ("initial_rope"; else the crane file's l) and where the script
    // gives it, for messages. Only a crane with a hoist can start at another length.
    std::optional<double> initial_rope{};
    std::string initial_rope_where{};
    // The drive's commands of the hoist events: the rope speed direction * v_max.
    std::vector<HoistCommand> hoist_commands(const HoistSettings& h) const;
    Vec4 initial_state() const;
    // Eq. (7): w1 = direction * alpha of the last event at or before t (0 before the first).
    double w1(double t, double alpha) const;
};

// Section V: pressed forward at 1 s, released at 7 s, run to 15 s.
OperatorScript paper_jog_script();
// The jog while the rope travels the hoist's whole range (lowering: l_min to l_max, else back):
// pressed at 1 s, the hoist driven from 1.001 s, released when the rope has arrived (at the
// paper's 7 s if that is later), then 8 s to settle.
OperatorScript hoisting_jog_script(const HoistSettings& h, bool lowering);

// {"t_end": 15, "events": [{"t": 1, "button": "forward"}, {"t": 2, "hoist": "down"}, ...]}:
// an event holds a button (forward, backward, release) or a hoist command (down, up, stop);
// optional "initial_sway" [rad], |.| <= 0.5. InputError naming the file and field.
OperatorScript read_operator_script(const std::string& path);

// InputError naming the script's first hoist event, or its initial_rope, if the crane has no hoist
// to obey it, or an initial_rope outside the hoist's [l_min, l_max].
void check_hoist_events(const OperatorScript& script, const CraneProblem& crane);
// What runs scripts on the constant-rope plant (explore) calls this: check_hoist_events, then
// InputError naming the first hoist event or the initial_rope, so that no run ignores one.
void refuse_hoist_events(const OperatorScript& script, const CraneProblem& crane, const std::string& runner);

// The hoisting plant of a script: the crane with the drive of the script's hoist events under the
// file's hoist limits, from the script's initial_rope (else the file's l), planned to t_end.
// InputError as check_hoist_events; the crane must have a hoist.
HoistingPlant hoisting_plant(const CraneProblem& crane, const OperatorScript& script);

struct NamedScript {
    std::string name;
    OperatorScript script;
};

// {"scripts": [{"name": "jog", "t_end": ..., "events": [...]}, ...]}: at least one, names
// unique and non-empty, each script as read_operator_script reads one.
std::vector<NamedScript> read_operator_scripts(const std::string& path);

// Payload travel after a release, in the direction it was moving (the paper's overshoot:
// the integral of the payload velocity from the release on), until the next event.
struct ReleaseMetrics {
    double t = 0;
    int direction = 0;  // of the motion before the release
    double max = 0, final = 0;  // largest and last travel [m]
};

struct RunMetrics {
    std::string controller;
    double max_abs_u = 0;  // [N]
    double max_abs_xdot = 0;  // cart velocity [m/s]
    double force_excess = 0;  // max(u - u_max, u_min - u, 0) [N]
    double velocity_excess = 0;  // max(xdot - xdot_max, xdot_min - xdot, 0) [m/s]
    double t95 = 0;  // from the first press until the payload velocity first reaches
        // 95% of alpha [s]; NaN if it never does
    double peak_pressed = 0;  // max payload velocity / alpha (in the press's direction) while
        // the first press holds: below 0.95 it says why t95 is NaN
    double sway_pressed = 0;  // max |sway angle| while a button is pressed [rad]
    double residual_sway = 0;  // max |sway angle| over the last 5 s of the run [rad]
    std::vector<ReleaseMetrics> releases;
    // The rope length range of a run on a hoisting plant [m]; NaN on a constant rope.
    double rope_min = std::numeric_limits<double>::quiet_NaN(), rope_max = rope_min;
    bool hoisting() const { return !std::isnan(rope_min); }
    // The largest travel after any release (the overshoot) [m]; 0 without releases.
    double largest_travel() const {
        double v = 0;
        for (const ReleaseMetrics& r : releases) v = std::max(v, r.max);
        return v;
    }
};

// The plant of a scenario: a constant rope (eq. (1), or the linear model), or the crane with its
// hoist, whose runs record the rope and whose outputs take it at each sub-step.
struct ScenarioPlant {
    Plant fixed;  // the constant-rope plant (unused on a hoisting one)
    std::optional<HoistingPlant> hoisting;

    ScenarioPlant() = default;
    ScenarioPlant(Plant p) : fixed(std::move(p)) {}  // implicit: a Plant is a scenario's plant
    ScenarioPlant(HoistingPlant h) : hoisting(std::move(h)) {}
    // y0..y3 of section II at sub-step i of a run on this plant.
    Vec4 outputs(const Trajectory& tr, std::size_t i) const;
};

// The operator's jog step at the rope length measured at a sample (l is NaN on a constant rope).
using AlphaAt = std::function<double(double l)>;

// The metrics of one run; t95 and peak_pressed relative to the jog step at each sample.
RunMetrics run_metrics(const std::string& controller, const Trajectory& tr, const ScenarioPlant& plant,
                       const OperatorScript& script, const AlphaAt& alpha, const Limits& limits);
// The same with one jog step alpha.
RunMetrics run_metrics(const std::string& controller, const Trajectory& tr, const ScenarioPlant& plant,
                       const OperatorScript& script, double alpha, const Limits& limits);

struct ScenarioRun {
    std::string controller;  // mpc, explicit, zv
    Trajectory trajectory;
    RunMetrics metrics;
};

// A controller to put in the loop: `make` builds a fresh instance (ZV keeps state) per run.
struct ControllerSpec {
    std::string name;  // mpc, mpc_fixed, mpc_reduced, explicit, schedule or zv: the CSV name, the figure style
    std::function<Controller()> make;  // blind to the rope: on a hoisting plant, one length's
    std::optional<double> alpha;  // its own jog step (a reduced formulation's); else the scenario's
    // On a hoisting plant, if set: a controller scheduled on the measured rope length (instead of
    // make), and its jog step at rope length l (instead of alpha). A controller family generated
    // for the hoist's range plugs in with these two.
    std::function<RopeController()> make_rope{};
    AlphaAt alpha_at{};
};

// Runs every controller on the plant under the script (w1 = direction * alpha, or alpha_at(l(t_k))
// on a hoisting plant), one run per thread, and computes their metrics against the controller
// model's limits.
std::vector<ScenarioRun> run_scenario(const std::vector<ControllerSpec>& controllers, const ScenarioPlant& plant,
                                      const OperatorScript& script, double alpha, double Ts, const Limits& limits,
                                      int threads = 2);

// Every sub-step: t, cart position/velocity, sway angle/rate, u, w1, payload position and
// velocity (exact trigonometry), overshoot (travel since the last release, 0 before), and on a
// hoisting plant the rope length l; t with 6 decimals, the rest with `digits` significant ones
// (17: every double as it is).
void write_csv(const ScenarioRun& run, const ScenarioPlant& plant, const OperatorScript& script,
               const std::string& path, int digits = 9);

// What the figures need besides the CSV files of the runs (dir/<controller>.csv).
struct FigureSettings {
    std::string title;  // e.g. "exact parameters"
    Limits limits;
    double dx_max = 0;
};

// The paper's figures (2-7, or 8-13 for another plant) as dir/force.png, cart_velocity.png,
// payload_velocity.png, sway_angle.png, payload_position.png, overshoot.png, and for hoisting
// runs rope_length.png; MPC blue solid, explicit controller green dashed, ZV grey dash-dot,
// limits and reference red dashed; and all of them as panels of overview.png. Returns the file
// names.
std::vector<std::string> write_figures(const std::vector<ScenarioRun>& runs, const FigureSettings& fig,
                                       const std::string& dir);

// The gnuplot script of each of those figures (without terminal and output).
struct FigureScript {
    std::string file;  // relative to dir
    std::string commands;
    int width = 0, height = 0;
};
std::vector<FigureScript> figure_scripts(const std::vector<ScenarioRun>& runs, const FigureSettings& fig,
                                         const std::string& dir);

std::string metrics_markdown(const std::vector<ScenarioRun>& runs, double dx_max);
std::string metrics_json(const std::vector<ScenarioRun>& runs, double alpha, double dx_max);

}  // namespace empcc
