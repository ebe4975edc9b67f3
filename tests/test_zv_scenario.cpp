// Section V: energy of the nonlinear crane, the ZV baseline, the scenario metrics, and the
// paper's jog with the generated explicit controller (linked, and loaded as `simulate` does).
#include "crane/alpha.hpp"
#include "core/error.hpp"
#include "tools/native.hpp"
#include "crane/qp.hpp"
#include "crane/scenario.hpp"
#include "crane/sim.hpp"
#include "crane/zv.hpp"

#include "sb_mpc.h"
#include "support/scratch.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

using namespace empcc;

namespace {

// Kinetic plus potential energy of eq. (1) without friction (payload at x + l sin theta,
// -l cos theta).
double energy(const CraneParams& p, const Vec4& x) {
    const double c = std::cos(x(2));
    return 0.5 * (p.mC + p.mp) * x(1) * x(1) + p.mp * p.l * c * x(1) * x(3) + 0.5 * p.mp * p.l * p.l * x(3) * x(3) -
           p.mp * p.g * p.l * c;
}

double max_abs_sway(const Trajectory& tr, double from, double to) {
    double m = 0;
    for (std::size_t i = 0; i < tr.t.size(); ++i)
        if (tr.t[i] >= from && tr.t[i] <= to) m = std::max(m, std::abs(tr.x[i](2)));
    return m;
}

CraneProblem sim_problem() { return load_crane_problem(EMPCC_SIM_CONFIG); }

// The linked float controller of EMPCC_SIM_CONFIG, as firmware calls it.
Controller linked_explicit() {
    return [](const Eigen::Vector4d& theta) {
        const sb_real_t th[SB_MPC_N_THETA] = {static_cast<float>(theta(0)), static_cast<float>(theta(1)),
                                              static_cast<float>(theta(2)), static_cast<float>(theta(3))};
        sb_real_t u0 = 0;
        const int status = sb_mpc_eval(th, &u0);
        if (status != SB_MPC_OK) throw NumericalError("sb_mpc_eval status " + std::to_string(status));
        return static_cast<double>(u0);
    };
}

}  // namespace

TEST_CASE("sim: without friction RK4 conserves the energy of the nonlinear crane") {
    CraneParams p{38, 10, 1.5, 0, 0, 9.81};
    const Vec4 x0(0, 0.2, 0.3, -0.4);
    // Free swing: E conserved. A constant force u: E - u x conserved (u's work).
    for (double u : {0.0, 40.0}) {
        const Trajectory tr = simulate(
            nonlinear_plant(p), [u](const Eigen::Vector4d&) { return u; }, [](double) { return 0.0; }, x0,
            {0.01, 10.0, 1e-3});
        const double e0 = energy(p, x0);
        double drift = 0;
        for (std::size_t i = 0; i < tr.t.size(); ++i)
            drift = std::max(drift, std::abs(energy(p, tr.x[i]) - u * tr.x[i](0) - e0));
        // RK4's energy error is O(h^4): ~1e-10 J here against a swing energy of ~5 J.
        INFO("u = " << u << " N: max |E - E0| = " << drift << " J");
        CHECK(drift < 1e-8);
    }
}

TEST_CASE("zv: impulse amplitudes and timing") {
    const ZVShaper undamped = zv_shaper({2.0, 0.0});
    CHECK(undamped.A1 == Approx(0.5).margin(1e-15));
    CHECK(undamped.A2 == Approx(0.5).margin(1e-15));
    CHECK(undamped.T2 == Approx(M_PI / 2.0).epsilon(1e-15));
    const ZVShaper damped = zv_shaper({2.0, 0.1});
    const double K = std::exp(-0.1 * M_PI / std::sqrt(1 - 0.01));
    CHECK(damped.A1 + damped.A2 == Approx(1.0).margin(1e-15));
    CHECK(damped.A2 / damped.A1 == Approx(K).epsilon(1e-14));
    CHECK(damped.T2 == Approx(M_PI / (2.0 * std::sqrt(0.99))).epsilon(1e-14));
}

TEST_CASE("zv: on the linear undamped crane the shaped step leaves < 1e-3 of the unshaped sway") {
    CraneProblem pb = sim_problem();
    pb.crane.Cp = 0;  // undamped rope
    pb.limits = {-1e6, 1e6, -10, 10};  // no saturation: ZV's cancellation is linear
    const VelocityLoop loop = velocity_loop(pb);
    const SwayMode mode = closed_loop_sway_mode(pb, loop, pb.mpc.Ts);
    // The loop is stiff: the sway is the pendulum's, a little damped by the cart's give.
    CHECK(mode.wn == Approx(std::sqrt(pb.crane.g / pb.crane.l)).epsilon(0.01));
    CHECK(mode.zeta > 0);
    CHECK(mode.zeta < 0.05);
    const Plant plant = linear_plant(linearise(pb.crane));
    const Reference step = [](double t) { return t >= 0.5 ? 0.6 : 0.0; };
    const SimSettings s{pb.mpc.Ts, 12.0, 1e-3};
    const Trajectory shaped = simulate(plant, zv_controller(pb, pb.mpc.Ts), step, Vec4::Zero(), s);
    const Trajectory raw =
        simulate(plant, shaped_velocity_controller(loop, ZVShaper{}, pb.mpc.Ts), step, Vec4::Zero(), s);
    const double r_shaped = max_abs_sway(shaped, 6.0, 12.0), r_raw = max_abs_sway(raw, 6.0, 12.0);
    INFO("residual sway on [6, 12] s: shaped " << r_shaped << " rad, unshaped " << r_raw << " rad");
    CHECK(r_raw > 1e-2);
    CHECK(r_shaped < 1e-3 * r_raw);
    // Shaping delays, it does not change, the cruise.
    CHECK(shaped.x.back()(1) == Approx(0.6).epsilon(1e-6));
}

TEST_CASE("scenario: operator scripts") {
    const OperatorScript paper = paper_jog_script();
    CHECK(paper.w1(0.99, 0.7) == 0.0);
    CHECK(paper.w1(1.0, 0.7) == 0.7);
    CHECK(paper.w1(6.99, 0.7) == 0.7);
    CHECK(paper.w1(7.0, 0.7) == 0.0);
    CHECK(paper.t_end == 15.0);

    const auto dir = empcc_test::scratch_dir() / "empcc_test_scripts";
    std::filesystem::create_directories(dir);
    const auto script = [&dir](const std::string& name, const std::string& text) {
        std::ofstream((dir / name).string()) << text;
        return (dir / name).string();
    };
    const OperatorScript both = read_operator_script(
        script("both.json", R"({"t_end": 20, "events": [{"t": 1, "button": "backward"}, {"t": 4, "button": "release"},
                         {"t": 9, "button": "forward"}, {"t": 12, "button": "release"}]})"));
    CHECK(both.w1(2, 0.5) == -0.5);
    CHECK(both.w1(5, 0.5) == 0.0);
    CHECK(both.w1(10, 0.5) == 0.5);
    CHECK(both.t_end == 20);
    const std::pair<const char*, const char*> bad[] = {
        {R"({"events": []})", "t_end"},
        {R"({"t_end": 5, "events": [{"t": 1, "button": "up"}]})", "events\\[0\\].button"},
        {R"({"t_end": 5, "events": [{"t": 2, "button": "forward"}, {"t": 2, "button": "release"}]})",
         "events\\[1\\].t"},
        {R"({"t_end": 5, "events": [{"t": 6, "button": "forward"}]})", "outside"},
        {R"({"t_end": -1, "events": []})", "t_end"},
        {R"({"t_end": 5, "events": [{"t": "x", "button": "forward"}]})", "events\\[0\\].t"},
        {R"({"t_end": 5, )", "invalid JSON"},
        {R"({"t_end": 5, "evnets": []})", "evnets: unknown field"},
        {R"({"t_end": 5, "events": [{"t": 1, "button": "forward", "hold": 2}]})", "events\\[0\\].hold: unknown field"},
        {R"({"t_end": 5, "events": [], "initial_sway": 0.6})", "initial_sway = 0.6: must be within"},
        {R"({"t_end": 5, "events": {}})", "events = \\{\\}: array expected"},
    };
    int k = 0;
    for (const auto& [text, field] : bad) {
        const std::string path = script("bad" + std::to_string(k++) + ".json", text);
        std::string message = "no error";
        try {
            read_operator_script(path);
        } catch (const InputError& e) {
            message = e.what();
        }
        CHECK_THAT(message, Catch::Matchers::Matches(".*" + std::string(field) + ".*"));
    }
    CHECK_THROWS_AS(read_operator_script((dir / "missing.json").string()), InputError);
    std::filesystem::remove_all(dir);
}

TEST_CASE("scenario: metrics of a hand-made run") {
    // A cart without sway: backward at -1 m/s from t = 2 s, released at 5 s, then coasting
    // at -exp(-(t - 5)): travel after release 1 - exp(-(t - 5)), t95 = 0.
    const CraneParams p{38, 10, 1.5, 20, 0.1, 9.81};
    Trajectory tr;
    for (int i = 0; i <= 1000; ++i) {
        const double t = i * 0.01;
        const double v = t < 2 ? 0 : t < 5 ? -1 : -std::exp(-(t - 5));
        const double x = t < 2 ? 0 : t < 5 ? -(t - 2) : -3 - (1 - std::exp(-(t - 5)));
        tr.t.push_back(t);
        tr.x.push_back(Vec4(x, v, 0, 0));
        tr.u.push_back(t < 3 ? -160 : 10);
        tr.w1.push_back(0);
    }
    const OperatorScript script{{{2, -1}, {5, 0}}, 10};
    const RunMetrics m = run_metrics("zv", tr, nonlinear_plant(p), script, 1.0, {-150, 150, -1.2, 1.2});
    CHECK(m.max_abs_u == 160);
    CHECK(m.force_excess == 10);
    CHECK(m.velocity_excess == 0);
    CHECK(m.max_abs_xdot == 1);
    CHECK(m.t95 == Approx(0).margin(1e-12));
    REQUIRE(m.releases.size() == 1);
    CHECK(m.releases[0].direction == -1);
    CHECK(m.releases[0].max == Approx(1 - std::exp(-5.0)).epsilon(1e-12));
    CHECK(m.releases[0].final == Approx(1 - std::exp(-5.0)).epsilon(1e-12));
    CHECK(m.residual_sway == 0);
    CHECK(m.peak_pressed == Approx(1).epsilon(1e-12));
    CHECK(m.sway_pressed == 0);
    // Sway of 0.05 rad while pressed and 0.2 rad after the release: only the first is "while
    // pressed". Against alpha = 2 m/s the cart's 1 m/s is a shortfall: t95 never, and why.
    Trajectory swaying = tr;
    for (std::size_t i = 0; i < swaying.t.size(); ++i)
        swaying.x[i](2) = swaying.t[i] >= 2 && swaying.t[i] < 5 ? 0.05 : swaying.t[i] >= 5 ? 0.2 : 0;
    const RunMetrics s2 = run_metrics("zv", swaying, nonlinear_plant(p), script, 2.0, {-150, 150, -1.2, 1.2});
    CHECK(std::isnan(s2.t95));
    CHECK(s2.sway_pressed == Approx(0.05).epsilon(1e-12));
    CHECK(s2.residual_sway == Approx(0.2).epsilon(1e-12));
    // The payload of a swinging pendulum moves at xdot + l thetadot cos(theta) = xdot here.
    CHECK(s2.peak_pressed == Approx(0.5).epsilon(1e-12));
    const std::string md = metrics_markdown({{"zv", swaying, s2}}, 0.5);
    CHECK(md.find("| never (at most 50.0 % of alpha while pressed) | 0.0500 |") != std::string::npos);
}

TEST_CASE("scenario: every figure's legend sits outside its axes") {
    const std::vector<ScenarioRun> runs = {{"mpc", {}, {}}, {"zv", {}, {}}};
    const std::vector<FigureScript> scripts =
        figure_scripts(runs, {"exact parameters", {-150, 150, -1.2, 1.2}, 0.5}, "d");
    REQUIRE(scripts.size() == 7);
    for (const FigureScript& f : scripts) {
        INFO(f.file);
        // Inside the axes (gnuplot's default, or any position without "above"/"below"/
        // "outside") the key covers the curves that run along the limits.
        std::size_t keys = 0;
        for (std::size_t at = f.commands.find("set key"); at != std::string::npos;
             at = f.commands.find("set key", at + 1)) {
            ++keys;
            const std::string line = f.commands.substr(at, f.commands.find('\n', at) - at);
            CHECK(line.find("above") != std::string::npos);
        }
        CHECK(keys == 1);
        CHECK(f.commands.find("set key") < f.commands.find("plot "));
        CHECK(f.commands.find("multiplot layout 3,2 title") == std::string::npos);  // the top row's keys would cover it
    }
}

TEST_CASE("scenario: the paper's jog with the generated explicit controller, exact plant and with errors") {
    const CraneProblem pb = sim_problem();
    const CraneProblem errors = load_crane_problem(std::string(EMPCC_SOURCE_DIR) + "/examples/paper_crane_errors.json");
    const double alpha = solve_alpha(release_problem(pb), pb.dx_max).alpha;
    const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    const std::vector<ControllerSpec> specs = {{"mpc", [&qp] { return online_mpc(qp); }, std::nullopt},
                                               {"explicit", [] { return linked_explicit(); }, std::nullopt},
                                               {"zv", [&pb] { return zv_controller(pb, pb.mpc.Ts); }, std::nullopt}};
    const OperatorScript script = paper_jog_script();
    const std::vector<ScenarioRun> exact =
        run_scenario(specs, nonlinear_plant(pb.crane), script, alpha, pb.mpc.Ts, pb.limits);
    const std::vector<ScenarioRun> wrong =
        run_scenario(specs, nonlinear_plant(errors.crane), script, alpha, pb.mpc.Ts, pb.limits);
    for (const auto* runs : {&exact, &wrong}) {
        const RunMetrics& e = (*runs)[1].metrics;
        INFO((runs == &exact ? "exact plant" : "plant with errors")
             << ": max |u| " << e.max_abs_u << ", max |xdot| " << e.max_abs_xdot << ", overshoot "
             << e.releases.at(0).max);
        CHECK(e.max_abs_u <= pb.limits.u_max);  // the runtime clamps: exactly within
        CHECK(e.force_excess == 0);
        // The velocity limit holds on the linear prediction; 0.01 m/s covers the nonlinear plant.
        CHECK(e.max_abs_xdot <= pb.limits.xdot_max + 0.01);
        CHECK(e.releases.at(0).max == Approx(pb.dx_max).epsilon(0.1));
        // What ships is the MPC: along the whole closed loop the float controller stays within
        // the float bound of the generated-C tests (1e-4 u_max per sample) of the online QP
        // (seen: 2.2e-4 N, i.e. 1.5e-6 u_max, on both plants).
        double du = 0;
        for (std::size_t i = 0; i < (*runs)[0].trajectory.u.size(); ++i)
            du = std::max(du, std::abs((*runs)[0].trajectory.u[i] - (*runs)[1].trajectory.u[i]));
        INFO("max |u_explicit - u_online| = " << du << " N");
        CHECK(du < 1e-4 * pb.limits.u_max);
    }
    // Section V: with parameter errors MPC damps the sway, ZV leaves it swinging.
    const double mpc_sway = wrong[1].metrics.residual_sway, zv_sway = wrong[2].metrics.residual_sway;
    INFO("residual sway with errors: explicit MPC " << mpc_sway << " rad, ZV " << zv_sway << " rad");
    CHECK(mpc_sway < 0.5 * zv_sway);
    // Exact plant: MPC stops the payload closer to dx_max than ZV does.
    CHECK(exact[1].metrics.releases.at(0).max < exact[2].metrics.releases.at(0).max);
}

TEST_CASE("native: the controller simulate loads is the linked one, bit for bit") {
    const NativeController c = NativeController::load(EMPCC_SIM_CONTROLLER_DIR);
    CHECK(c.prefix() == "sb");
    CHECK_FALSE(c.real_double());
    CHECK(c.n_theta() == 4);
    CHECK(c.Ts() == Approx(0.01).epsilon(1e-7));
    CHECK(c.u_max() == 150);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1.5, 1.5);
    for (int i = 0; i < 2000; ++i) {
        const Eigen::Vector4d th(U(rng), 0.3 * U(rng), U(rng), U(rng));
        double native_u = 0;
        const int native_status = c.eval(th, native_u);
        const sb_real_t t[4] = {static_cast<float>(th(0)), static_cast<float>(th(1)), static_cast<float>(th(2)),
                                static_cast<float>(th(3))};
        sb_real_t linked_u = 0;
        const int linked_status = sb_mpc_eval(t, &linked_u);
        // The same C, both compiled by the host cc without fast-math: the same IEEE operations.
        REQUIRE(native_status == linked_status);
        REQUIRE(native_u == static_cast<double>(linked_u));
    }
    double u = 0;
    CHECK_THROWS_AS(c.eval(Eigen::VectorXd::Zero(3), u), InputError);
    CHECK_THROWS_AS(NativeController::load("/nonexistent/dir"), InputError);
}
