// Closed-loop runs while hoisting (issue 34): the one sampling loop on the hoisting plant, the
// references scheduled on the rope length (the MPC re-formed at l, ZV scheduled on l, alpha(l)),
// and simulate's runs on a crane file with a hoist.
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "crane/alpha.hpp"
#include "crane/qp.hpp"
#include "crane/scenario.hpp"
#include "crane/schedule.hpp"
#include "crane/zv.hpp"
#include "support/scratch.hpp"
#include "tools/simulate.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace empcc;

namespace {

const std::string examples = std::string(EMPCC_SOURCE_DIR) + "/examples/";
const HoistSettings paper_hoist{0.5, 3, 0.5, 0.5};

// The blocked paper crane (c = 5 blocks: a cheap QP) with the paper hoist.
CraneProblem blocked_with_hoist() {
    CraneProblem pb = load_crane_problem(EMPCC_SIM_CONFIG);
    pb.hoist = paper_hoist;
    return pb;
}

// A script that moves the cart both ways, from an initial sway, on a constant rope.
OperatorScript two_way_script() {
    OperatorScript s{{{1.0, 1}, {4.0, 0}, {6.0, -1}, {8.5, 0}}, 12.0};
    s.initial_sway = 0.05;
    return s;
}

// max |a - b| / max |a| over the states and forces of two runs of the same length.
double relative_difference(const Trajectory& a, const Trajectory& b) {
    REQUIRE(a.t.size() == b.t.size());
    double diff = 0, scale = 0;
    for (std::size_t i = 0; i < a.t.size(); ++i) {
        diff = std::max({diff, (a.x[i] - b.x[i]).cwiseAbs().maxCoeff(), std::abs(a.u[i] - b.u[i]) / 150});
        scale = std::max(scale, a.x[i].cwiseAbs().maxCoeff());
    }
    return diff / scale;
}

Trajectory run(const HoistingPlant& plant, const RopeController& c, const OperatorScript& s, double alpha) {
    return simulate(plant, c, [&s, alpha](double t) { return s.w1(t, alpha); }, s.initial_state(),
                    {0.01, s.t_end, 1e-3});
}

}  // namespace

TEST_CASE("hoist runs: a hoisting run without hoist events is the constant-rope run", "[hoist_runs]") {
    const CraneProblem pb = blocked_with_hoist();
    const OperatorScript script = two_way_script();
    const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    const std::vector<ControllerSpec> specs = {{"mpc", [&qp] { return online_mpc_fast(qp); }, std::nullopt},
                                               {"zv", [&pb] { return zv_controller(pb, 0.01); }, std::nullopt}};
    const auto fixed = run_scenario(specs, nonlinear_plant(pb.crane), script, 0.9, 0.01, pb.limits);
    const auto hoisting = run_scenario(specs, hoisting_plant(pb, script), script, 0.9, 0.01, pb.limits);
    for (std::size_t i = 0; i < specs.size(); ++i) {
        CAPTURE(specs[i].name);
        CHECK(relative_difference(fixed[i].trajectory, hoisting[i].trajectory) <= 1e-12);
        const RunMetrics &a = fixed[i].metrics, &b = hoisting[i].metrics;
        CHECK(b.rope_min == pb.crane.l);
        CHECK(b.rope_max == pb.crane.l);
        CHECK(!a.hoisting());
        REQUIRE(a.releases.size() == b.releases.size());
        for (std::size_t r = 0; r < a.releases.size(); ++r) CHECK(b.releases[r].max == Approx(a.releases[r].max));
        CHECK(b.residual_sway == Approx(a.residual_sway));
    }
}

TEST_CASE("hoist runs: the MPC re-formed at a constant rope is online_mpc_fast's run", "[hoist_runs]") {
    const CraneProblem pb = blocked_with_hoist();
    const OperatorScript script = two_way_script();
    const HoistingPlant plant = hoisting_plant(pb, script);
    const Controller fast = online_mpc_fast(to_mpqp(build_crane_qp(pb), pb.domain));
    const Trajectory a = run(
        plant, [&fast](const Eigen::Vector4d& th, double) { return fast(th); }, script, 0.9);
    const Trajectory b = run(plant, reformed_mpc(pb), script, 0.9);
    CHECK(relative_difference(a, b) <= 1e-12);
    CHECK_THROWS_WITH(reformed_mpc(pb)(Eigen::Vector4d::Zero(), std::nan("")),
                      Catch::Contains("it needs the rope length measured on a hoisting plant"));
}

TEST_CASE("hoist runs: ZV scheduled on a constant rope is zv_controller's run", "[hoist_runs]") {
    const CraneProblem pb = blocked_with_hoist();
    const OperatorScript script = two_way_script();
    const HoistingPlant plant = hoisting_plant(pb, script);
    const Controller zv = zv_controller(pb, 0.01);
    const Trajectory a = run(
        plant, [&zv](const Eigen::Vector4d& th, double) { return zv(th); }, script, 0.9);
    const Trajectory b = run(plant, scheduled_zv_controller(pb, 0.01), script, 0.9);
    CHECK(relative_difference(a, b) <= 1e-12);
}

TEST_CASE("hoist runs: alpha(l) interpolated within 2e-4 m/s of the roots solved between its knots", "[hoist_runs]") {
    // The refinement holds tol = 1e-4 at every interval's midpoint; a quarter of the way in, where
    // nothing was solved, the error may be larger: twice tol is an overshoot error of ~1e-4 m.
    const CraneProblem pb = load_crane_problem(examples + "paper_crane_hoist.json");
    const AlphaSchedule s = alpha_schedule(pb, {0.5, 3.0}, 2);
    CHECK(s.l.size() > 26);  // refined at the kink where the velocity limit stops binding
    CHECK(s.alpha.front() == pb.limits.xdot_max);
    CHECK(s.at(1.5) == Approx(0.985095325).margin(1e-6));  // the paper's alpha at its rope length
    std::vector<double> quarters;
    for (std::size_t i = 0; i + 1 < s.l.size(); ++i)
        for (double f : {0.25, 0.75}) quarters.push_back(s.l[i] + f * (s.l[i + 1] - s.l[i]));
    std::vector<double> direct(quarters.size());
    parallel(2, quarters.size(), [&](std::size_t i) {
        const CraneProblem at = at_rope_length(pb, quarters[i]);
        direct[i] = alpha_by_bracketing(release_problem(at), at.dx_max).alpha;
    });
    double worst = 0;
    for (std::size_t i = 0; i < quarters.size(); ++i) worst = std::max(worst, std::abs(s.at(quarters[i]) - direct[i]));
    CHECK(worst <= 2e-4);
}

namespace {

struct HoistRuns {
    RunMetrics mpc, mpc_fixed, zv;
};

HoistRuns hoisting_jog(const std::string& script) {
    const SimulationSetup setup =
        prepare_simulation({examples + "paper_crane_hoist.json", "", examples + script, {"mpc", "mpc_fixed", "zv"}, 2});
    const Simulation sim = run_simulation(setup, "", "-");
    REQUIRE(sim.runs.size() == 3);
    for (const ScenarioRun& r : sim.runs) {
        CHECK(r.metrics.rope_min == 0.5);
        CHECK(r.metrics.rope_max == 3.0);
        REQUIRE(r.metrics.releases.size() == 1);
    }
    return {sim.runs[0].metrics, sim.runs[1].metrics, sim.runs[2].metrics};
}

}  // namespace

TEST_CASE("hoist runs: lowering and raising during the jog, the re-formed MPC beats the frozen one and ZV",
          "[hoist_runs]") {
    // Independent implementation (issue 34): lowering 0.5 -> 3 m, re-formed 0.522 m / 0.10 deg,
    // the 1.5 m MPC 0.663 m / 0.90 deg; raising 3 -> 0.5 m, 0.428 m / 0.001 deg and 0.522 m /
    // 13.6 deg. Overshoot within 0.01 m (its 3 digits, and the hoist starting 1 ms after the press
    // here), residual sway within 0.002 rad (the issue's sway tolerance). ZV is scheduled
    // differently there (0.803 m / 0.83 deg, 0.542 m / 0.47 deg), so only its order is checked.
    const double deg = M_PI / 180;
    struct Case {
        const char* script;
        double mpc, mpc_sway, fixed, fixed_sway;
    };
    for (const Case c : {Case{"jog_lowering.json", 0.522, 0.10 * deg, 0.663, 0.90 * deg},
                         Case{"jog_raising.json", 0.428, 0.001 * deg, 0.522, 13.6 * deg}}) {
        CAPTURE(c.script);
        const HoistRuns r = hoisting_jog(c.script);
        const double mpc = r.mpc.releases[0].max, fixed = r.mpc_fixed.releases[0].max, zv = r.zv.releases[0].max;
        CHECK(mpc == Approx(c.mpc).margin(0.01));
        CHECK(fixed == Approx(c.fixed).margin(0.01));
        CHECK(r.mpc.residual_sway == Approx(c.mpc_sway).margin(0.002));
        CHECK(r.mpc_fixed.residual_sway == Approx(c.fixed_sway).margin(0.002));
        CHECK(mpc <= 0.5 + 0.03);
        CHECK(mpc < fixed);
        CHECK(mpc < zv);
        CHECK(r.mpc.residual_sway < r.mpc_fixed.residual_sway);
        CHECK(r.mpc.residual_sway < r.zv.residual_sway);
        CHECK(std::max(r.mpc.force_excess, r.mpc.velocity_excess) <= 1e-3);
    }
}

TEST_CASE("hoist runs: ZV scheduled on l(t) leaves less sway than ZV designed at the file's length", "[hoist_runs]") {
    // Lowering: 0.010 rad against 0.079; raising: 0.014 against 0.32.
    const CraneProblem pb = load_crane_problem(examples + "paper_crane_hoist.json");
    for (const char* name : {"jog_lowering.json", "jog_raising.json"}) {
        CAPTURE(name);
        const OperatorScript script = read_operator_script(examples + name);
        const std::vector<ControllerSpec> specs = {
            {"zv", {}, std::nullopt, [&pb] { return scheduled_zv_controller(pb, 0.01); }},
            {"zv_fixed", [&pb] { return zv_controller(pb, 0.01); }, std::nullopt}};
        const auto runs = run_scenario(specs, hoisting_plant(pb, script), script, 0.9, 0.01, pb.limits);
        CHECK(runs[0].metrics.residual_sway < 0.3 * runs[1].metrics.residual_sway);
    }
}

TEST_CASE("hoist runs: simulate refuses mpc_fixed and hoist commands without a hoist", "[hoist_runs]") {
    const std::string hoist_file = examples + "paper_crane_hoist.json", plain = examples + "paper_crane.json";
    CHECK_THROWS_WITH(prepare_simulation({plain, "", "", {"mpc_fixed"}, 2}),
                      Catch::Contains("--controller mpc_fixed: ") && Catch::Contains("has no \"hoist\" section"));
    CHECK_THROWS_WITH(prepare_simulation({plain, "", examples + "jog_lowering.json", {"mpc"}, 2}),
                      Catch::Contains("jog_lowering.json: events[1]: a hoist command, but the crane file") &&
                          Catch::Contains("has no \"hoist\" section"));
    SimulationSetup s;
    s.problem = s.plant_problem = load_crane_problem(hoist_file);
    CHECK(resolve_controllers({"all"}, s) == std::vector<std::string>{"mpc", "mpc_fixed", "explicit", "zv"});
    s.problem = s.plant_problem = load_crane_problem(plain);
    CHECK(resolve_controllers({"all"}, s) == std::vector<std::string>{"mpc", "explicit", "zv"});
    OperatorScript start_at = paper_jog_script();
    start_at.initial_rope = 3.5;
    start_at.initial_rope_where = "jog.json: initial_rope";
    CHECK_THROWS_WITH(check_hoist_events(start_at, load_crane_problem(hoist_file)),
                      Catch::Contains("jog.json: initial_rope = 3.5 m is outside the hoist's range [0.5, 3.0] m"));
    CHECK_THROWS_WITH(check_hoist_events(start_at, load_crane_problem(plain)),
                      Catch::Contains("jog.json: initial_rope: a rope length to start from, but the crane file"));
}

TEST_CASE("hoist runs: the CSV's rope length column follows the drive", "[hoist_runs]") {
    const CraneProblem pb = blocked_with_hoist();
    const OperatorScript script = read_operator_script(examples + "jog_lowering.json");
    const HoistingPlant plant = hoisting_plant(pb, script);
    const std::vector<ControllerSpec> specs = {
        {"zv", {}, std::nullopt, [&pb] { return scheduled_zv_controller(pb, 0.01); }}};
    const auto runs = run_scenario(specs, plant, script, 0.9, 0.01, pb.limits);
    const std::string path = (empcc_test::scratch_dir() / "hoist_runs_zv.csv").string();
    write_csv(runs[0], plant, script, path);
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    CHECK(line == "t,x,xdot,theta,thetadot,u,w1,payload_position,payload_velocity,overshoot,l");
    double worst = 0, lo = 10, hi = 0;
    std::size_t rows = 0;
    while (std::getline(in, line)) {
        std::stringstream ss(line);
        std::vector<double> v;
        for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
        REQUIRE(v.size() == 11);
        worst = std::max(worst, std::abs(v[10] - plant.drive.at(v[0]).l));
        lo = std::min(lo, v[10]), hi = std::max(hi, v[10]);
        ++rows;
    }
    CHECK(rows == runs[0].trajectory.t.size());
    CHECK(worst <= 1e-8);  // %.9g of lengths below 10 m
    CHECK(lo == 0.5);
    CHECK(hi == 3.0);
    std::filesystem::remove(path);
}

TEST_CASE("hoist runs: the generated family in the loop follows the MPC re-formed at l(t)", "[hoist_runs]") {
    // The lab rig's family (tests/CMakeLists.txt: generated_fam) while the load is lowered from
    // 0.3 to 1.2 m during the jog. Targets of issue 34 for hoisting: overshoot within 0.03 m of
    // the reference, residual sway at most its + 0.002 rad.
    const std::string script = (empcc_test::scratch_dir() / "family_lowering.json").string();
    std::ofstream(script) << R"({"t_end": 15, "initial_rope": 0.3, "events": [{"t": 1, "button": "forward"},
        {"t": 1.001, "hoist": "down"}, {"t": 7, "button": "release"}]})";
    const SimulationSetup setup = prepare_simulation({EMPCC_FAMILY_CONFIG, "", script, {"mpc", "explicit"}, 2});
    const Simulation sim = run_simulation(setup, EMPCC_FAMILY_DIR, "fam");
    REQUIRE(sim.native);
    CHECK(sim.native->family());
    REQUIRE(sim.runs.size() == 2);
    const RunMetrics &mpc = sim.runs[0].metrics, &fam = sim.runs[1].metrics;
    CHECK(sim.runs[1].controller == "explicit");
    CHECK(fam.rope_min == Approx(0.3));
    CHECK(fam.rope_max == Approx(1.2));
    REQUIRE(mpc.releases.size() == 1);
    REQUIRE(fam.releases.size() == 1);
    CHECK(std::abs(fam.releases[0].max - mpc.releases[0].max) <= 0.03);
    CHECK(fam.residual_sway <= mpc.residual_sway + 0.002);
    CHECK(sim.counts.calls->load() == 750);  // 15 s at Ts = 0.02 s: every sample went to the family
    CHECK(sim.counts.flagged->load() <= 7);  // a clamped theta now and then (measured 2), not as a rule
    // While pressed the operator's w1 is the family's own alpha at the rope length of the sample.
    const Trajectory& tr = sim.runs[1].trajectory;
    for (double t : {2.0, 4.0, 6.0}) {
        const std::size_t i = static_cast<std::size_t>(std::lround(t / 1e-3));
        CAPTURE(t);
        CHECK(tr.w1[i] == sim.native->alpha_at(tr.rope[i].l));
    }
}
