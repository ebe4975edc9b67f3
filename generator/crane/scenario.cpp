#include "crane/scenario.hpp"

#include "core/json_input.hpp"

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/gnuplot.hpp"
#include "core/parallel.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

namespace empcc {

double OperatorScript::w1(double t, double alpha) const {
    int d = 0;
    for (const ButtonEvent& e : events) {
        if (e.t > t) break;
        d = e.direction;
    }
    return d * alpha;
}

Vec4 OperatorScript::initial_state() const { return Vec4(0, 0, initial_sway, 0); }

std::vector<HoistCommand> OperatorScript::hoist_commands(const HoistSettings& h) const {
    std::vector<HoistCommand> c;
    for (const HoistEvent& e : hoist) c.push_back({e.t, e.direction * h.v_max});
    return c;
}

void check_hoist_events(const OperatorScript& script, const CraneProblem& crane) {
    const std::string no_hoist = ", but the crane file " + crane.source + " has no \"hoist\" section";
    if (!script.hoist.empty() && !crane.hoist)
        throw InputError(script.hoist.front().where + ": a hoist command" + no_hoist);
    if (!script.initial_rope) return;
    const double l = *script.initial_rope;
    if (!crane.hoist) throw InputError(script.initial_rope_where + ": a rope length to start from" + no_hoist);
    if (!(l >= crane.hoist->l_min && l <= crane.hoist->l_max))
        throw InputError(script.initial_rope_where + " = " + field::show(l) + " m is outside the hoist's range [" +
                         field::show(crane.hoist->l_min) + ", " + field::show(crane.hoist->l_max) + "] m of " +
                         crane.source);
}

void refuse_hoist_events(const OperatorScript& script, const CraneProblem& crane, const std::string& runner) {
    check_hoist_events(script, crane);
    if (!script.hoist.empty())
        throw InputError(script.hoist.front().where + ": " + runner +
                         " runs scripts on a constant rope; hoist commands are not simulated there yet");
    if (script.initial_rope)
        throw InputError(script.initial_rope_where + ": " + runner +
                         " runs scripts on a constant rope, at the crane file's length");
}

HoistingPlant hoisting_plant(const CraneProblem& crane, const OperatorScript& script) {
    check_hoist_events(script, crane);
    if (!crane.hoist) throw std::logic_error("hoisting_plant: " + crane.source + " has no hoist");
    const double l0 = script.initial_rope.value_or(crane.crane.l);
    return {crane.crane, HoistDrive(*crane.hoist, l0, script.hoist_commands(*crane.hoist), script.t_end)};
}

OperatorScript paper_jog_script() { return {{{paper_jog::t_press, 1}, {paper_jog::t_release, 0}}, paper_jog::t_end}; }

OperatorScript hoisting_jog_script(const HoistSettings& h, bool lowering) {
    const double start = paper_jog::t_press + 0.001;
    const double release = std::max(paper_jog::t_release, start + (h.l_max - h.l_min) / h.v_max + h.v_max / h.a_max);
    OperatorScript s{{{paper_jog::t_press, 1}, {release, 0}}, release + 8};
    s.hoist = {{start, lowering ? 1 : -1, lowering ? "hoisting jog: down" : "hoisting jog: up"}};
    s.initial_rope = lowering ? h.l_min : h.l_max;
    s.initial_rope_where = "hoisting jog";
    return s;
}

namespace {

using namespace field;

// Longer runs than an hour are no jog: the cap keeps a hostile file from asking for 1e300 s.
constexpr double max_script_seconds = 3600;
// 0.5 rad (29 deg): a load picked up that far off-centre is not a jog's business.
constexpr double max_initial_sway = 0.5;

nlohmann::json read_json(const std::string& path, const char* what) {
    if (!std::ifstream(path)) throw InputError(path + ": cannot open the " + what);
    return parse_json(read_file(path), path);
}

// One event, button or hoist, appended to its list; after: the previous event's time, if any.
// Returns its time.
double parse_event(const Node& e, double t_end, std::optional<double> after, OperatorScript& s) {
    check_object(e, {"t", "button", "hoist"});
    const Node t = required(e, "t");
    const double time = number(t);
    if (!(time >= 0 && time < t_end)) t.fail("is outside [0, t_end) = [0, " + show(t_end) + ") s");
    if (after && !(time > *after)) t.fail("must be after the previous event (t = " + show(*after) + ")");
    const auto button = find(e, "button"), hoist = find(e, "hoist");
    if (button.has_value() == hoist.has_value()) e.fail("must hold either \"button\" or \"hoist\"");
    const std::string b = text(button ? *button : *hoist);
    if (hoist) {
        const int d = b == "down" ? 1 : b == "up" ? -1 : 0;
        if (d == 0 && b != "stop") hoist->fail("must be \"down\", \"up\" or \"stop\"");
        s.hoist.push_back({time, d, e.where()});
        return time;
    }
    const int d = b == "forward" ? 1 : b == "backward" ? -1 : 0;
    if (d == 0 && b != "release") button->fail("must be \"forward\", \"backward\" or \"release\"");
    s.events.push_back({time, d});
    return time;
}

// One script; keys: the fields its object may hold.
OperatorScript parse_operator_script(const Node& n, const std::vector<std::string>& keys) {
    check_object(n, keys);
    OperatorScript s;
    const Node t_end = required(n, "t_end");
    s.t_end = number(t_end);
    if (!(s.t_end > 0 && s.t_end <= max_script_seconds))
        t_end.fail("must be in (0, " + show(max_script_seconds) + "] s");
    const Node events = required(n, "events");
    std::optional<double> last;
    for (std::size_t i = 0; i < array_size(events); ++i) last = parse_event(element(events, i), s.t_end, last, s);
    if (const auto sway = find(n, "initial_sway")) {
        s.initial_sway = number(*sway);
        if (!(std::abs(s.initial_sway) <= max_initial_sway))
            sway->fail("must be within [-" + show(max_initial_sway) + ", " + show(max_initial_sway) + "] rad");
    }
    if (const auto rope = find(n, "initial_rope")) {  // its range is the crane's (check_hoist_events)
        s.initial_rope = number(*rope);
        if (!(*s.initial_rope > 0)) rope->fail("must be > 0 m");
        s.initial_rope_where = rope->where();
    }
    return s;
}

}  // namespace

OperatorScript read_operator_script(const std::string& path) {
    const nlohmann::json j = read_json(path, "operator script");
    return parse_operator_script(Node{j, "", path}, {"description", "t_end", "events", "initial_sway", "initial_rope"});
}

std::vector<NamedScript> read_operator_scripts(const std::string& path) {
    const nlohmann::json j = read_json(path, "operator scripts");
    const Node top{j, "", path};
    check_object(top, {"description", "scripts"});
    const Node scripts = required(top, "scripts");
    if (array_size(scripts) == 0) scripts.fail("must hold at least one script");
    std::vector<NamedScript> out;
    for (std::size_t i = 0; i < array_size(scripts); ++i) {
        const Node e = element(scripts, i);
        OperatorScript script = parse_operator_script(e, {"name", "t_end", "events", "initial_sway", "initial_rope"});
        const Node name_node = required(e, "name");
        const std::string n = name(name_node);
        for (const NamedScript& prev : out)
            if (prev.name == n) name_node.fail("used twice");
        out.push_back({n, std::move(script)});
    }
    return out;
}

namespace {

// Travel since the last release before sample i, in the direction of the motion released
// (0 before the first release); per release, the samples it covers.
struct Overshoot {
    std::vector<double> travel;
    std::vector<ReleaseMetrics> releases;
};

Overshoot overshoot(const Trajectory& tr, const ScenarioPlant& plant, const OperatorScript& script) {
    Overshoot o;
    o.travel.assign(tr.t.size(), 0.0);
    int moving = 0;
    for (std::size_t e = 0; e < script.events.size(); ++e) {
        const ButtonEvent& ev = script.events[e];
        if (ev.direction != 0 || moving == 0) {
            moving = ev.direction;
            continue;
        }
        const double until =
            e + 1 < script.events.size() ? script.events[e + 1].t : std::numeric_limits<double>::infinity();
        ReleaseMetrics r{ev.t, moving, -std::numeric_limits<double>::infinity(), 0};
        double y_release = 0;
        bool started = false;
        for (std::size_t i = 0; i < tr.t.size(); ++i) {
            if (tr.t[i] < ev.t - 1e-12 || tr.t[i] >= until - 1e-12) continue;
            const double y = plant.outputs(tr, i)(PayloadPosition);
            if (!started) y_release = y, started = true;
            o.travel[i] = moving * (y - y_release);
            r.max = std::max(r.max, o.travel[i]);
            r.final = o.travel[i];
        }
        if (started) o.releases.push_back(r);
        moving = 0;
    }
    return o;
}

}  // namespace

Vec4 ScenarioPlant::outputs(const Trajectory& tr, std::size_t i) const {
    if (!tr.rope.empty()) return hoisting_outputs(tr.x[i], tr.rope[i]);
    if (hoisting) throw std::logic_error("a run on the hoisting plant without its rope");
    return fixed.outputs(tr.x[i]);
}

namespace {

// The rope length measured at the sample of sub-step i (NaN on a constant rope).
double sampled_rope(const Trajectory& tr, std::size_t i) {
    if (tr.rope.empty()) return std::numeric_limits<double>::quiet_NaN();
    const std::size_t k = tr.substeps > 0 ? static_cast<std::size_t>(tr.substeps) : 1;
    return tr.rope[i - i % k].l;
}

// The pressing metrics: t95, the peak while the first press holds, the sway while pressed.
void pressing_metrics(RunMetrics& m, const Trajectory& tr, const ScenarioPlant& plant, const OperatorScript& script,
                      const AlphaAt& alpha) {
    const auto first_press =
        std::find_if(script.events.begin(), script.events.end(), [](const ButtonEvent& e) { return e.direction != 0; });
    const bool pressed_once = first_press != script.events.end();
    const double press_end = !pressed_once || first_press + 1 == script.events.end()
                                 ? std::numeric_limits<double>::infinity()
                                 : (first_press + 1)->t;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
        if (script.w1(tr.t[i], 1.0) != 0) m.sway_pressed = std::max(m.sway_pressed, std::abs(tr.x[i](2)));
        if (!pressed_once || tr.t[i] < first_press->t - 1e-12 || tr.t[i] >= press_end - 1e-12) continue;
        const double v = first_press->direction * plant.outputs(tr, i)(PayloadVelocity) / alpha(sampled_rope(tr, i));
        m.peak_pressed = std::max(m.peak_pressed, v);
        if (std::isnan(m.t95) && v >= 0.95) m.t95 = tr.t[i] - first_press->t;
    }
}

}  // namespace

RunMetrics run_metrics(const std::string& controller, const Trajectory& tr, const ScenarioPlant& plant,
                       const OperatorScript& script, const AlphaAt& alpha, const Limits& lim) {
    RunMetrics m;
    m.controller = controller;
    m.t95 = std::numeric_limits<double>::quiet_NaN();
    const double t_window = tr.t.back() - 5.0;
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
        const double u = tr.u[i], xd = tr.x[i](1);
        m.max_abs_u = std::max(m.max_abs_u, std::abs(u));
        m.max_abs_xdot = std::max(m.max_abs_xdot, std::abs(xd));
        m.force_excess = std::max({m.force_excess, u - lim.u_max, lim.u_min - u});
        m.velocity_excess = std::max({m.velocity_excess, xd - lim.xdot_max, lim.xdot_min - xd});
        if (tr.t[i] >= t_window - 1e-12) m.residual_sway = std::max(m.residual_sway, std::abs(tr.x[i](2)));
    }
    pressing_metrics(m, tr, plant, script, alpha);
    m.releases = overshoot(tr, plant, script).releases;
    if (!tr.rope.empty()) m.rope_min = m.rope_max = tr.rope.front().l;
    for (const RopeMotion& r : tr.rope) m.rope_min = std::min(m.rope_min, r.l), m.rope_max = std::max(m.rope_max, r.l);
    return m;
}

RunMetrics run_metrics(const std::string& controller, const Trajectory& tr, const ScenarioPlant& plant,
                       const OperatorScript& script, double alpha, const Limits& limits) {
    return run_metrics(
        controller, tr, plant, script, [alpha](double) { return alpha; }, limits);
}

namespace {

// One controller's run: on a hoisting plant its rope-scheduled controller and jog step where it
// brings them; the constant-rope controller (and alpha) otherwise.
ScenarioRun run_controller(const ControllerSpec& c, const ScenarioPlant& plant, const OperatorScript& script,
                           double alpha, double Ts, const Limits& limits) {
    const double a = c.alpha.value_or(alpha);
    const AlphaAt step = plant.hoisting && c.alpha_at ? c.alpha_at : AlphaAt([a](double) { return a; });
    const SimSettings s{Ts, script.t_end, 1e-3};
    ScenarioRun run;
    run.controller = c.name;
    if (plant.hoisting) {
        const HoistDrive& drive = plant.hoisting->drive;
        const Reference w1 = [&](double t) { return script.w1(t, step(drive.at(t).l)); };
        run.trajectory = c.make_rope ? simulate(*plant.hoisting, c.make_rope(), w1, script.initial_state(), s)
                                     : simulate(*plant.hoisting, c.make(), w1, script.initial_state(), s);
    } else {
        if (!c.make) throw std::logic_error(c.name + ": a rope-scheduled controller needs a hoisting plant");
        const Reference w1 = [&script, a](double t) { return script.w1(t, a); };
        run.trajectory = simulate(plant.fixed, c.make(), w1, script.initial_state(), s);
    }
    run.metrics = run_metrics(c.name, run.trajectory, plant, script, step, limits);
    return run;
}

}  // namespace

std::vector<ScenarioRun> run_scenario(const std::vector<ControllerSpec>& controllers, const ScenarioPlant& plant,
                                      const OperatorScript& script, double alpha, double Ts, const Limits& limits,
                                      int threads) {
    std::vector<ScenarioRun> runs(controllers.size());
    parallel(threads, controllers.size(),
             [&](std::size_t i) { runs[i] = run_controller(controllers[i], plant, script, alpha, Ts, limits); });
    return runs;
}

void write_csv(const ScenarioRun& run, const ScenarioPlant& plant, const OperatorScript& script,
               const std::string& path, int digits) {
    const Trajectory& tr = run.trajectory;
    const std::vector<double> travel = overshoot(tr, plant, script).travel;
    const bool rope = !tr.rope.empty();
    AtomicFile file(path);
    std::ostream& f = file.out();
    f << "t,x,xdot,theta,thetadot,u,w1,payload_position,payload_velocity,overshoot" << (rope ? ",l\n" : "\n");
    char line[512];
    for (std::size_t i = 0; i < tr.t.size(); ++i) {
        const Vec4 y = plant.outputs(tr, i);
        const int d = digits;
        int n = std::snprintf(line, sizeof line, "%.6f,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g", tr.t[i], d,
                              tr.x[i](0), d, tr.x[i](1), d, tr.x[i](2), d, tr.x[i](3), d, tr.u[i], d, tr.w1[i], d,
                              y(PayloadPosition), d, y(PayloadVelocity), d, travel[i]);
        if (rope) n += std::snprintf(line + n, sizeof line - static_cast<std::size_t>(n), ",%.*g", d, tr.rope[i].l);
        f << line << '\n';
    }
    file.commit();
}

namespace {

std::string style(const std::string& controller) {
    if (controller == "mpc") return "lc rgb '#1f4fd0' lw 2 dt 1";
    if (controller == "explicit") return "lc rgb '#20a020' lw 2 dt 2";
    if (controller == "mpc_reduced") return "lc rgb '#d07010' lw 2 dt 3";
    if (controller == "mpc_fixed") return "lc rgb '#9030b0' lw 2 dt 5";
    return "lc rgb '#707070' lw 2 dt 4";  // zv
}

// A run's name in legends and tables; on a hoisting plant mpc and zv are the rope-scheduled
// references of simulate (tools/simulate.hpp).
std::string label(const ScenarioRun& run) {
    const std::string& controller = run.controller;
    const bool hoisting = !run.trajectory.rope.empty();
    if (controller == "mpc") return hoisting ? "MPC re-formed at l(t) (online QP)" : "MPC (online QP)";
    if (controller == "zv" && hoisting) return "ZV input shaping scheduled on l(t)";
    if (controller == "explicit") return "explicit MPC (generated C)";
    if (controller == "mpc_reduced") return "MPC, reduced formulation (online QP)";
    if (controller == "mpc_fixed") return "MPC at the file's rope length (online QP)";
    if (controller == "schedule") return "the family's rule over full MPCs (online QPs)";
    return "ZV input shaping";
}

struct Figure {
    const char* file;
    const char* what;
    const char* unit;
    int column;
    std::vector<std::pair<double, std::string>> lines;  // constant lines: value, title
    bool reference = false;  // the operator's w1 (column 7) as a red dashed line
};

// The figures of the runs: the paper's six, and the rope length (the CSV's column 11) for runs on
// a hoisting plant.
std::vector<Figure> figures_of(const std::vector<ScenarioRun>& runs, const FigureSettings& fig) {
    const Limits& L = fig.limits;
    std::vector<Figure> figures = {
        {"force.png", "Force on the cart", "u [N]", 6, {{L.u_max, "force limits"}, {L.u_min, ""}}},
        {"cart_velocity.png", "Cart velocity", "xdot [m/s]", 3, {{L.xdot_max, "velocity limits"}, {L.xdot_min, ""}}},
        {"payload_velocity.png", "Payload velocity", "y1 [m/s]", 9, {}, true},
        {"sway_angle.png", "Sway angle", "theta [rad]", 4, {}},
        {"payload_position.png", "Payload position", "y0 [m]", 8, {}},
        {"overshoot.png", "Position overshoot after release", "travel after release [m]", 10, {{fig.dx_max, "dx_max"}}},
    };
    if (std::any_of(runs.begin(), runs.end(), [](const ScenarioRun& r) { return !r.trajectory.rope.empty(); }))
        figures.push_back({"rope_length.png", "Rope length", "l [m]", 11, {}});
    return figures;
}

std::string plot_command(const std::vector<ScenarioRun>& runs, const Figure& f, const std::string& title,
                         const std::string& dir) {
    std::ostringstream g;
    g << "set title " << gnuplot_quote(title) << "\nset ylabel " << gnuplot_quote(f.unit) << "\nplot ";
    const char* sep = "";
    for (const ScenarioRun& r : runs) {
        g << sep << gnuplot_file((std::filesystem::path(dir) / (r.controller + ".csv")).string())
          << " every ::1 using 1:" << f.column << " with lines " << style(r.controller) << " title "
          << gnuplot_quote(label(r));
        sep = ", \\\n     ";
    }
    if (f.reference && !runs.empty())
        g << sep << gnuplot_file((std::filesystem::path(dir) / (runs.front().controller + ".csv")).string())
          << " every ::1 using 1:7 with lines lc rgb '#d02020' lw 1.5 dt 2 title 'reference w1'";
    for (const auto& [value, t] : f.lines)
        g << sep << value << " with lines lc rgb '#d02020' lw 1.5 dt 2 "
          << (t.empty() ? "notitle" : "title " + gnuplot_quote(t));
    return g.str() + "\n";
}

}  // namespace

std::vector<FigureScript> figure_scripts(const std::vector<ScenarioRun>& runs, const FigureSettings& fig,
                                         const std::string& dir) {
    const std::vector<Figure> figures = figures_of(runs, fig);
    const bool seven = figures.size() > 6;
    const std::string common =
        "set termoption noenhanced\nset autoscale xfix\nset datafile separator ','\nset grid\nset xlabel 't [s]'\n"
        "set offsets 0, 0, graph 0.05, graph 0.05\n";
    std::vector<FigureScript> scripts;
    // Legends above the axes, in a row: inside, they sit on the curves (the force and velocity
    // curves run along the top and bottom limits). The overview has no title of its own, which
    // the top row's legends would cover; its panels carry the figures' titles.
    std::string panels =
        common + "set key above horizontal font ',8'\nset multiplot layout " + (seven ? "4,2" : "3,2") + "\n";
    for (const Figure& f : figures) {
        const std::string title = std::string(f.what) + " (" + fig.title + ")";
        scripts.push_back(
            {f.file, common + "set key above horizontal\n" + plot_command(runs, f, title, dir), 900, 520});
        panels += plot_command(runs, f, title, dir);
    }
    scripts.push_back({"overview.png", panels + "unset multiplot\n", 1400, seven ? 1700 : 1300});
    return scripts;
}

std::vector<std::string> write_figures(const std::vector<ScenarioRun>& runs, const FigureSettings& fig,
                                       const std::string& dir) {
    std::vector<std::string> written;
    for (const FigureScript& s : figure_scripts(runs, fig, dir)) {
        run_gnuplot(s.commands, (std::filesystem::path(dir) / s.file).string(), s.width, s.height);
        written.push_back(s.file);
    }
    return written;
}

namespace {

std::string fixed(double v, int digits) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

// "never" with the reason: how close the payload came while the first press held (the
// steady-state shortfall of a controller whose cost trades tracking against force).
std::string t95_text(const RunMetrics& x) {
    if (!std::isnan(x.t95)) return fixed(x.t95, 2);
    return "never (at most " + fixed(100 * x.peak_pressed, 1) + " % of alpha while pressed)";
}

}  // namespace

std::string metrics_markdown(const std::vector<ScenarioRun>& runs, double dx_max) {
    // Runs on a hoisting plant gain the rope length range they covered.
    const bool rope = std::any_of(runs.begin(), runs.end(), [](const ScenarioRun& r) { return r.metrics.hoisting(); });
    std::ostringstream m;
    m << "| controller | max abs u [N] | max abs cart velocity [m/s] | force / velocity limit exceeded by | "
         "t to 95% of alpha [s] | sway while pressed [rad] | overshoot after release max / final [m] (dx_max "
      << fixed(dx_max, 2) << ") | residual sway, last 5 s [rad] |" << (rope ? " rope length [m] |" : "")
      << "\n|---|---|---|---|---|---|---|---|" << (rope ? "---|" : "") << "\n";
    for (const ScenarioRun& r : runs) {
        const RunMetrics& x = r.metrics;
        std::string releases;
        for (const ReleaseMetrics& rel : x.releases)
            releases += (releases.empty() ? "" : "; ") + fixed(rel.max, 3) + " / " + fixed(rel.final, 3);
        m << "| " << label(r) << " | " << fixed(x.max_abs_u, 2) << " | " << fixed(x.max_abs_xdot, 4) << " | "
          << fixed(x.force_excess, 3) << " N / " << fixed(x.velocity_excess, 4) << " m/s | " << t95_text(x) << " | "
          << fixed(x.sway_pressed, 4) << " | " << (releases.empty() ? "-" : releases) << " | "
          << fixed(x.residual_sway, 5) << " |";
        if (rope) m << " " << (x.hoisting() ? fixed(x.rope_min, 3) + " - " + fixed(x.rope_max, 3) : "-") << " |";
        m << "\n";
    }
    return m.str();
}

std::string metrics_json(const std::vector<ScenarioRun>& runs, double alpha, double dx_max) {
    nlohmann::json j;
    j["alpha"] = alpha;
    j["dx_max"] = dx_max;
    for (const ScenarioRun& r : runs) {
        const RunMetrics& x = r.metrics;
        nlohmann::json c = {{"max_abs_u", x.max_abs_u},
                            {"max_abs_cart_velocity", x.max_abs_xdot},
                            {"force_limit_excess", x.force_excess},
                            {"velocity_limit_excess", x.velocity_excess},
                            {"t95", std::isnan(x.t95) ? nlohmann::json(nullptr) : nlohmann::json(x.t95)},
                            {"peak_velocity_pressed_over_alpha", x.peak_pressed},
                            {"sway_pressed", x.sway_pressed},
                            {"residual_sway_last_5s", x.residual_sway},
                            {"releases", nlohmann::json::array()}};
        for (const ReleaseMetrics& rel : x.releases)
            c["releases"].push_back({{"t", rel.t},
                                     {"direction", rel.direction},
                                     {"overshoot_max", rel.max},
                                     {"overshoot_final", rel.final}});
        if (x.hoisting()) c["rope_length"] = {{"min", x.rope_min}, {"max", x.rope_max}};
        j["controllers"][r.controller] = c;
    }
    return j.dump(2) + "\n";
}

}  // namespace empcc
