// The hoisting plant (crane/hoist.hpp): eq. (1) with a constant rope, the energy balance with
// the hoist's work while the rope is lowered, and the drive's limits.
#include "crane/hoist.hpp"

#include "core/error.hpp"
#include "crane/scenario.hpp"
#include "support/scratch.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

using namespace empcc;

namespace {

const CraneParams paper{38, 10, 1.5, 20, 0.1, 9.81};
const HoistSettings paper_hoist{0.5, 3, 0.5, 0.5};

// A velocity loop on the jog's reference, saturated at the paper's force limits: a force that
// moves the cart, swings the load and brakes again.
double jog_force(const Eigen::Vector4d& theta) { return std::clamp(200 * (theta(3) - theta(0)), -150.0, 150.0); }
double jog_w1(double t) { return t >= 1 && t < 5 ? 0.9 : 0.0; }

// The state and the hoist's work W = integral of Q_l l' dt, integrated together by rk4.
using Vec5 = Eigen::Matrix<double, 5, 1>;

// Without the Coriolis terms 2 l' theta' the equations are those of the plant with a generalised
// force 2 mp l l' theta' on theta (a friction of Cp - 2 mp l l') and 2 mp l' theta' cos theta on x.
struct Variant {
    CraneParams p;
    double u;
};
Variant without_coriolis(const CraneParams& p, const Vec4& x, double u, const RopeMotion& r) {
    CraneParams q = p;
    q.Cp = p.Cp - 2 * p.mp * r.l * r.v;
    return {q, u + 2 * p.mp * r.v * x(3) * std::cos(x(2))};
}

// Free swing (no friction, no force) from 0.1 rad while the rope is lowered 0.5 -> 3 m from
// t = 1 s at 0.5 m/s, ramped at 0.5 m/s^2 (it arrives at 7 s): the largest |E(t) - E(0) - W(t)|
// over 8 s, relative to mp g l_max.
double balance_error(double dt, bool coriolis) {
    const CraneParams p{38, 10, 0.5, 0, 0, 9.81};
    const HoistDrive drive(paper_hoist, 0.5, {{1.0, paper_hoist.v_max}}, 8.0);
    const auto f = [&](double t, const Vec5& z, double mid) {
        const RopeMotion r = drive.at(t, mid);
        const Vec4 x = z.head<4>();
        const Variant v = coriolis ? Variant{p, 0.0} : without_coriolis(p, x, 0.0, r);
        Vec5 dz;
        dz << hoisting_rhs(v.p, x, v.u, r), hoist_force(v.p, x, v.u, r) * r.v;
        return dz;
    };
    Vec5 z;
    z << 0, 0, 0.1, 0, 0;
    const double e0 = crane_energy(p, z.head<4>(), drive.at(0));
    double worst = 0;
    const long n = std::lround(8.0 / dt);
    for (long i = 0; i < n; ++i) {
        const double t = static_cast<double>(i) * dt, mid = t + dt / 2;
        z = rk4([&](double ti, const Vec5& zi) { return f(ti, zi, mid); }, t, z, dt);
        const double e = crane_energy(p, z.head<4>(), drive.at(t + dt, mid));
        worst = std::max(worst, std::abs(e - e0 - z(4)));
    }
    REQUIRE(drive.at(8.0).l == 3.0);
    return worst / (p.mp * p.g * paper_hoist.l_max);
}

}  // namespace

TEST_CASE("hoist: with a constant rope the hoisting plant is the eq. (1) plant exactly", "[hoist]") {
    const HoistingPlant hoisting{paper, HoistDrive(paper_hoist, paper.l, {}, 10.0)};
    const SimSettings s{0.01, 10.0, 1e-3};
    const Trajectory a = simulate(nonlinear_plant(paper), jog_force, jog_w1, Vec4(0, 0, 0.05, 0), s);
    const Trajectory b = simulate(hoisting, jog_force, jog_w1, Vec4(0, 0, 0.05, 0), s);
    REQUIRE(a.x.size() == b.x.size());
    double diff = 0, swing = 0;
    for (std::size_t i = 0; i < a.x.size(); ++i) {
        diff = std::max(diff, (a.x[i] - b.x[i]).cwiseAbs().maxCoeff());
        swing = std::max(swing, std::abs(a.x[i](2)));
        const RopeMotion r = hoisting.drive.at(a.t[i]);
        CHECK(hoisting_outputs(b.x[i], r) == nonlinear_outputs(paper, a.x[i]));
    }
    CHECK(diff == 0);
    CHECK(swing > 0.05);  // the jog moved the load
}

// RK4's global error is O(dt^4): halving dt shrinks the balance error 16-fold. The drive's
// acceleration switches at 1, 2, 6 and 7 s, on every step grid here, so the order holds
// throughout. The order is measured at dt = 5e-3 and 2.5e-3, where the error (~1e-11 of
// mp g l_max, from the 4.4 rad/s swing on 0.5 m) is far above rounding; at dt = 1e-3 it is
// ~1e-14, near rounding (8000 steps of a 300 J energy), hence the bound 1e-12 there.
TEST_CASE("hoist: the energy balance holds to RK4's accuracy, the hoist's work included", "[hoist]") {
    const double e1 = balance_error(5e-3, true), e2 = balance_error(2.5e-3, true), e3 = balance_error(1e-3, true);
    const double broken = balance_error(1e-3, false);
    std::printf(
        "hoist energy balance / (mp g l_max): dt 5e-3: %.3g, 2.5e-3: %.3g (ratio %.2f), 1e-3: %.3g; "
        "without Coriolis: %.3g\n",
        e1, e2, e1 / e2, e3, broken);
    CHECK(e3 < 1e-12);
    CHECK(e1 / e2 > 14.5);
    CHECK(e1 / e2 < 17.5);
    CHECK(broken > 0.01);  // dropping 2 l' theta' breaks the balance by percents
}

TEST_CASE("hoist: the drive follows its commands within v_max, a_max and the range", "[hoist]") {
    const HoistSettings h{0.5, 3, 0.5, 0.25};
    // down, reversed while moving, stopped, down past l_max, a too fast command up past l_min
    const HoistDrive drive(h, 1.0, {{0.5, 0.5}, {3, -0.5}, {5, 0}, {8, 0.5}, {20, -9}}, 40.0);
    const double dt = 1e-3;
    RopeMotion prev = drive.at(0);
    for (double t = dt; t <= 40; t += dt) {
        const RopeMotion r = drive.at(t);
        CHECK(std::abs(r.v) <= h.v_max * (1 + 1e-12));
        CHECK(std::abs(r.a) <= h.a_max);
        CHECK(r.l >= h.l_min);
        CHECK(r.l <= h.l_max);
        CHECK(std::abs(r.v - prev.v) <= h.a_max * dt * (1 + 1e-9));  // speed continuous, ramped
        CHECK(std::abs(r.l - prev.l) <= h.v_max * dt * (1 + 1e-9));
        prev = r;
    }
    CHECK(drive.at(2.5).v == 0.5);  // reached the command after v_max / a_max = 2 s
    CHECK(drive.at(7.5).v == 0.0);  // stopped
    CHECK(drive.at(19.0).l == 3.0);  // braked to stop exactly at l_max
    CHECK(drive.at(19.0).v == 0.0);
    CHECK(drive.at(39.0).l == 0.5);  // -9 m/s clamped to -v_max, stopped at l_min
    CHECK(drive.at(39.0).v == 0.0);
    CHECK(drive.at(23.0).v == -0.5);
}

TEST_CASE("hoist: operator scripts with hoist commands, and the crane file they need", "[hoist]") {
    const auto dir = empcc_test::scratch_dir() / "empcc_test_hoist_scripts";
    std::filesystem::create_directories(dir);
    const auto script = [&dir](const std::string& name, const std::string& text) {
        std::ofstream((dir / name).string()) << text;
        return (dir / name).string();
    };
    const std::string lowering = script("lowering.json", R"({"t_end": 20, "events": [{"t": 1, "button": "forward"},
        {"t": 2, "hoist": "down"}, {"t": 7, "button": "release"}, {"t": 8, "hoist": "stop"}, {"t": 9, "hoist": "up"}]})");
    const OperatorScript s = read_operator_script(lowering);
    REQUIRE(s.events.size() == 2);
    REQUIRE(s.hoist.size() == 3);
    CHECK(s.hoist[0].t == 2);
    CHECK(s.hoist[0].direction == 1);
    CHECK(s.hoist[1].direction == 0);
    CHECK(s.hoist[2].direction == -1);
    CHECK(s.w1(7.5, 0.5) == 0.0);  // the buttons alone make w1
    CHECK(s.w1(2.5, 0.5) == 0.5);
    const std::vector<HoistCommand> c = s.hoist_commands(paper_hoist);
    REQUIRE(c.size() == 3);
    CHECK(c[0].speed == 0.5);
    CHECK(c[2].speed == -0.5);
    CHECK(c[2].t == 9);

    CraneProblem crane;
    crane.source = "crane.json";
    CHECK_THROWS_WITH(
        check_hoist_events(s, crane),
        Catch::Contains(
            "lowering.json: events[1]: a hoist command, but the crane file crane.json has no \"hoist\" section"));
    CHECK_THROWS_WITH(refuse_hoist_events(s, crane, "simulate"), Catch::Contains("events[1]: a hoist command, but"));
    CHECK_NOTHROW(check_hoist_events(paper_jog_script(), crane));
    crane.hoist = paper_hoist;
    CHECK_NOTHROW(check_hoist_events(s, crane));
    CHECK_THROWS_WITH(refuse_hoist_events(s, crane, "simulate"),
                      Catch::Contains("events[1]: simulate runs scripts on a constant rope"));

    const std::pair<const char*, const char*> bad[] = {
        {R"({"t_end": 5, "events": [{"t": 1, "hoist": "lower"}]})",
         "events[0].hoist = \"lower\": must be \"down\", \"up\" or \"stop\""},
        {R"({"t_end": 5, "events": [{"t": 1, "hoist": "down", "button": "forward"}]})",
         "events[0] = {\"button\":\"forward\",\"hoist\":\"down\",\"t\":1}: must hold either \"button\" or \"hoist\""},
        {R"({"t_end": 5, "events": [{"t": 1}]})", "events[0] = {\"t\":1}: must hold either"},
        {R"({"t_end": 5, "events": [{"t": 1, "hoist": "down", "speed": 2}]})", "events[0].speed: unknown field"},
        {R"({"t_end": 5, "events": [{"t": 2, "button": "forward"}, {"t": 2, "hoist": "up"}]})",
         "events[1].t = 2: must be after the previous event"},
        {R"({"t_end": 5, "events": [{"t": 2, "hoist": "up"}, {"t": 1, "button": "forward"}]})",
         "events[1].t = 1: must be after the previous event (t = 2"},
        {R"({"t_end": 5, "events": [{"t": 1, "hoist": 1}]})", "events[0].hoist = 1: string expected"},
    };
    int k = 0;
    for (const auto& [text, message] : bad) {
        const std::string path = script("bad" + std::to_string(k++) + ".json", text);
        CHECK_THROWS_WITH(read_operator_script(path), Catch::Contains(message));
    }
    std::filesystem::remove_all(dir);
}
