// Model (eqs. 1-6) and its discretisation.
#include "crane/model.hpp"
#include "support/problems.hpp"

#include <catch2/catch.hpp>
#include <unsupported/Eigen/MatrixFunctions>

using namespace empcc;

namespace {
const CraneParams paper{38, 10, 1.5, 20, 0.1, 9.81};

// Classic RK4 on x' = Ax + Bu with u held: the reference "small steps" integrator.
Vec4 rk4_linear(const LinearModel& m, Vec4 x, double u, double T, int steps) {
    const double h = T / steps;
    auto f = [&](const Vec4& s) -> Vec4 { return m.A * s + m.B * u; };
    for (int i = 0; i < steps; ++i) {
        const Vec4 k1 = f(x), k2 = f(x + h / 2 * k1), k3 = f(x + h / 2 * k2), k4 = f(x + h * k3);
        x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return x;
}
}  // namespace

TEST_CASE("linear model is eq. (2) written as x' = Ax + Bu") {
    const LinearModel m = linearise(paper);
    // Any state/input: (2) must hold with xddot, thetaddot taken from A x + B u.
    for (int trial = 0; trial < 20; ++trial) {
        const Vec4 x = Vec4::Random();
        const double u = 100 * Eigen::VectorXd::Random(1)(0);
        const Vec4 dx = m.A * x + m.B * u;
        const double xdd = dx(1), thdd = dx(3), xd = x(1), th = x(2), thd = x(3);
        const auto& p = paper;
        CHECK((p.mp + p.mC) * xdd + p.mp * p.l * thdd + p.Cc * xd == Approx(u).margin(1e-10));
        CHECK(p.mp * xdd + p.mp * p.l * thdd + p.Cp / p.l * thd + p.mp * p.g * th == Approx(0).margin(1e-10));
        CHECK(dx(0) == xd);
        CHECK(dx(2) == thd);
    }
    // The erratum: A(2,4) = Cp/(l mC), not Cp/mC.
    CHECK(m.A(1, 3) == Approx(paper.Cp / (paper.l * paper.mC)));
}

TEST_CASE("linearisation is the Jacobian of the nonlinear model (1) at rest") {
    const LinearModel m = linearise(paper);
    const double h = 1e-6;
    for (int j = 0; j < 4; ++j) {
        Vec4 e = Vec4::Zero();
        e(j) = h;
        const Vec4 col = (nonlinear_rhs(paper, e, 0) - nonlinear_rhs(paper, -e, 0)) / (2 * h);
        for (int i = 0; i < 4; ++i) CHECK(col(i) == Approx(m.A(i, j)).margin(1e-7));
    }
    const Vec4 bcol = (nonlinear_rhs(paper, Vec4::Zero(), h) - nonlinear_rhs(paper, Vec4::Zero(), -h)) / (2 * h);
    for (int i = 0; i < 4; ++i) CHECK(bcol(i) == Approx(m.B(i)).margin(1e-9));
}

TEST_CASE("ZOH discretisation matches a truncated series and the continuous response") {
    const LinearModel m = linearise(paper);
    const double Ts = 0.01;
    const DiscreteModel d = discretise_zoh(m, Ts);

    // Series: Ad = sum (A Ts)^k / k!, Bd = sum A^k Ts^(k+1)/(k+1)! B, 25 terms (converged in double).
    Mat4 Ad = Mat4::Identity(), term = Mat4::Identity();
    Vec4 Bd = m.B * Ts, bterm = m.B * Ts;
    for (int k = 1; k < 25; ++k) {
        term = term * m.A * Ts / k;
        Ad += term;
        bterm = m.A * bterm * Ts / (k + 1);
        Bd += bterm;
    }
    CHECK((d.Ad - Ad).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((d.Bd - Bd).cwiseAbs().maxCoeff() < 1e-16);

    // One sample of the continuous ODE with u held, integrated by RK4 with 1000 sub-steps
    // (RK4 global error ~ (1e-5)^4 * |A|^4: far below the 1e-12 asked).
    for (int trial = 0; trial < 10; ++trial) {
        const Vec4 x = Vec4::Random();
        const double u = 150 * Eigen::VectorXd::Random(1)(0);
        const Vec4 ode = rk4_linear(m, x, u, Ts, 1000);
        CHECK((d.Ad * x + d.Bd * u - ode).cwiseAbs().maxCoeff() < 1e-12);
    }
}

TEST_CASE("discrete model reproduces eq. (2) integrated with small steps over 2 s") {
    const LinearModel m = linearise(paper);
    const DiscreteModel d = discretise_zoh(m, 0.01);
    Vec4 xd = Vec4(0, 0.3, 0.05, -0.1), xc = xd;
    for (int k = 0; k < 200; ++k) {
        const double u = 150 * std::sin(0.05 * k);  // piecewise-constant input
        xd = d.Ad * xd + d.Bd * u;
        xc = rk4_linear(m, xc, u, 0.01, 100);
    }
    CHECK((xd - xc).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("Euler discretisation is first order") {
    const LinearModel m = linearise(paper);
    const DiscreteModel e = discretise_euler(m, 0.01);
    CHECK(e.Ad == Mat4::Identity() + m.A * 0.01);
    CHECK(e.Bd == m.B * 0.01);
}
