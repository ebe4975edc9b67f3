// Closed-loop simulation: RK4 plant, ZOH on the sampled force, the jog scenario.
#include "crane/alpha.hpp"
#include "core/error.hpp"
#include "crane/qp.hpp"
#include "crane/sim.hpp"
#include "support/problems.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <random>

using namespace empcc;

namespace {
const CraneParams paper{38, 10, 1.5, 20, 0.1, 9.81};

// A controller that ignores theta and plays u(k) = 100 sin(k) + 30: any held sequence.
Controller open_loop_sequence() {
    auto k = std::make_shared<int>(0);
    return [k](const Eigen::Vector4d&) { return 100 * std::sin((*k)++) + 30; };
}
}  // namespace

TEST_CASE("sim: linear plant with u held matches the ZOH discrete model at the sample instants") {
    const LinearModel m = linearise(paper);
    const DiscreteModel d = discretise_zoh(m, 0.01);
    const Vec4 x0(0.1, -0.2, 0.05, 0.3);
    const Trajectory tr =
        simulate(linear_plant(m), open_loop_sequence(), [](double) { return 0.0; }, x0, {0.01, 3.0, 1e-3});
    REQUIRE(tr.substeps == 10);
    REQUIRE(tr.t.size() == 3001);
    Vec4 x = x0;
    for (size_t k = 0; k * 10 < tr.t.size(); ++k) {
        const size_t i = k * 10;
        INFO("sample " << k);
        CHECK((tr.x[i] - x).cwiseAbs().maxCoeff() < 1e-9);
        if (i + 10 < tr.t.size()) {
            for (size_t j = i; j < i + 10; ++j) CHECK(tr.u[j] == tr.u[i]);  // held over the period
            x = d.Ad * x + d.Bd * tr.u[i];
        }
    }
}

TEST_CASE("sim: the nonlinear crane tends to the linear model for small motions") {
    // Nonlinear terms are quadratic in the amplitude: the gap shrinks ~100x per 10x smaller input.
    double previous = 0;
    for (double scale : {1.0, 0.1, 0.01}) {
        auto u = [scale](const Eigen::Vector4d&) { return 20 * scale; };
        auto w = [](double) { return 0.0; };
        const SimSettings s{0.01, 4.0, 1e-3};
        const Trajectory lin = simulate(linear_plant(linearise(paper)), u, w, Vec4::Zero(), s);
        const Trajectory nl = simulate(nonlinear_plant(paper), u, w, Vec4::Zero(), s);
        const double gap = (lin.x.back() - nl.x.back()).cwiseAbs().maxCoeff() / scale;
        INFO("scale " << scale << ": relative gap " << gap);
        if (previous > 0) CHECK(gap < 0.2 * previous);
        previous = gap;
    }
}

TEST_CASE("sim: settings are validated") {
    const Plant plant = linear_plant(linearise(paper));
    auto zero = [](const Eigen::Vector4d&) { return 0.0; };
    auto w = [](double) { return 0.0; };
    CHECK_THROWS_AS(simulate(plant, zero, w, Vec4::Zero(), {0.01, 1.0, 3e-3}), InputError);
    CHECK_THROWS_AS(simulate(plant, zero, w, Vec4::Zero(), {0.01, 0.0, 1e-3}), InputError);
}

TEST_CASE("sim: release overshoot is the payload travel after release") {
    // Frictionless pendulum-free motion: cart at constant speed 0.5 m/s, no force, no sway.
    CraneParams p = paper;
    p.Cc = 0;
    const Plant plant = linear_plant(linearise(p));
    const Trajectory tr = simulate(
        plant, [](const Eigen::Vector4d&) { return 0.0; }, [](double) { return 0.0; }, Vec4(0, 0.5, 0, 0),
        {0.01, 2.0, 1e-3});
    const ReleaseOvershoot o = release_overshoot(tr, plant, 0.5);
    CHECK(o.final == Approx(0.75).margin(1e-12));
    CHECK(o.max == Approx(0.75).margin(1e-12));
    CHECK(o.x_release(1) == Approx(0.5).margin(1e-15));
}

TEST_CASE("sim: jog under the online MPC (c = 5, shortened) tracks w1 and stops") {
    const CraneProblem pb = test::paper_crane(5);
    const ReleaseProblem rp = release_problem(pb);
    const double alpha = alpha_by_bracketing(rp, 0.3).alpha;
    const JogScenario jog{alpha, 0.1, 2.5, 4.5};
    const ClosedLoopCheck c = closed_loop_check(pb, rp, jog);
    // The release state is near the steady state x0 = (0, alpha, 0, 0) of (19) (at c = 5 the
    // receding horizon settles ~10% above w1: the zero tail makes it front-load force) ...
    CHECK(c.linear.x_release(1) == Approx(alpha).epsilon(0.2));
    CHECK(std::abs(c.linear.x_release(2)) < 1e-2);
    // ... the payload stops forward, and the nonlinear crane overshoots about as the linear model.
    CHECK(c.linear.max > 0);
    CHECK(c.linear.max < 2 * c.predicted);
    CHECK(c.nonlinear.max == Approx(c.linear.max).epsilon(0.05));
    CHECK(c.predicted == Approx(0.3).margin(1e-9));
    // The two plants ran on two threads: the same run alone gives the same numbers.
    const ReleaseOvershoot alone = jog_overshoot(linear_plant(linearise(pb.crane)), online_mpc(rp.qp), jog, pb.mpc.Ts);
    CHECK(alone.max == c.linear.max);
    CHECK(alone.final == c.linear.final);
}

TEST_CASE("sim: the fast online MPC gives the reference QP's first move") {
    // c = 10 on the paper crane: degenerate active sets (velocity rows) and saturation, where
    // the dual QP's KKT check must either pass with the exact answer or hand over to CGAL.
    const CraneProblem pb = test::paper_crane(10);
    const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    const Controller fast = online_mpc_fast(qp), exact = online_mpc(qp);
    std::mt19937_64 rng(3);
    double worst = 0;
    int compared = 0;
    for (int i = 0; i < 300; ++i) {
        Eigen::Vector4d theta;
        for (int j = 0; j < 4; ++j)
            theta(j) = std::uniform_real_distribution<double>(qp.theta_box.lo(j), qp.theta_box.hi(j))(rng);
        double u_exact = 0;
        try {
            u_exact = exact(theta);
        } catch (const NumericalError&) {  // infeasible there: the fast one must say so too
            CHECK_THROWS_AS(fast(theta), NumericalError);
            continue;
        }
        worst = std::max(worst, std::abs(fast(theta) - u_exact));
        ++compared;
    }
    CHECK(compared > 100);
    // 1e-7 u_max: the KKT check accepts 1e-9 relative residuals, and u0 moves with them by
    // at most the conditioning of the active rows (well below this on the crane).
    CHECK(worst <= 1e-7 * pb.limits.u_max);
}
