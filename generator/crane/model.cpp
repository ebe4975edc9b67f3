#include "crane/model.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

namespace empcc {

LinearModel linearise(const CraneParams& p) {
    // From (2): subtracting the second equation from the first gives
    //   mC xddot = u - Cc xdot + (Cp/l) thetadot + mp g theta,
    // and the second then gives thetaddot = -(xddot + g theta)/l - Cp/(mp l^2) thetadot.
    const double mC = p.mC, mp = p.mp, l = p.l, g = p.g;
    LinearModel m;
    m.A << 0, 1, 0, 0, 0, -p.Cc / mC, g * mp / mC, p.Cp / (l * mC), 0, 0, 0, 1, 0, p.Cc / (l * mC),
        -g * (mp + mC) / (l * mC), -p.Cp * (mp + mC) / (l * l * mp * mC);
    m.B << 0, 1 / mC, 0, -1 / (l * mC);
    m.C << 1, 0, l, 0,  // y0 = x + l theta
        0, 1, 0, l,  // y1 = xdot + l thetadot
        0, 0, 0, 1,  // y2 = thetadot
        0, 1, 0, 0;  // y3 = xdot
    return m;
}

Vec4 hoisting_rhs(const CraneParams& p, const Vec4& x, double u, const RopeMotion& r) {
    // The Euler-Lagrange equations (design.md, "Hoisting") are linear in (x'', theta''): a 2x2
    // mass-matrix system, eq. (1)'s with the rope's motion on the right-hand side (the theta row
    // times mp, as eq. (1) writes it).
    const double xd = x(1), th = x(2), thd = x(3), l = r.l;
    const double s = std::sin(th), c = std::cos(th);
    const double m11 = p.mp + p.mC, m12 = p.mp * l * c;
    const double m21 = p.mp * c, m22 = p.mp * l;
    const double r1 = u - p.Cc * xd + p.mp * l * thd * thd * s - p.mp * (r.a * s + 2 * r.v * thd * c);
    const double r2 = -p.Cp / l * thd - p.mp * p.g * s - p.mp * 2 * r.v * thd;
    const double det = m11 * m22 - m12 * m21;  // = mp l (mC + mp sin^2) > 0
    Vec4 dx;
    dx << xd, (r1 * m22 - m12 * r2) / det, thd, (m11 * r2 - m21 * r1) / det;
    return dx;
}

Vec4 hoisting_outputs(const Vec4& x, const RopeMotion& r) {
    const double s = std::sin(x(2)), c = std::cos(x(2));
    Vec4 y;
    y << x(0) + r.l * s, x(1) + r.v * s + r.l * x(3) * c, x(3), x(1);
    return y;
}

Vec4 nonlinear_rhs(const CraneParams& p, const Vec4& x, double u) { return hoisting_rhs(p, x, u, {p.l, 0, 0}); }

Vec4 nonlinear_outputs(const CraneParams& p, const Vec4& x) { return hoisting_outputs(x, {p.l, 0, 0}); }

DiscreteModel discretise_zoh(const LinearModel& m, double Ts) {
    Eigen::Matrix<double, 5, 5> aug = Eigen::Matrix<double, 5, 5>::Zero();
    aug.topLeftCorner<4, 4>() = m.A * Ts;
    aug.topRightCorner<4, 1>() = m.B * Ts;
    const Eigen::Matrix<double, 5, 5> e = aug.exp();
    return {e.topLeftCorner<4, 4>(), e.topRightCorner<4, 1>(), m.C, Ts};
}

DiscreteModel discretise_euler(const LinearModel& m, double Ts) {
    return {Mat4::Identity() + m.A * Ts, m.B * Ts, m.C, Ts};
}

}  // namespace empcc
