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

Vec4 nonlinear_rhs(const CraneParams& p, const Vec4& x, double u) {
    // Eq. (1) is linear in (xddot, thetaddot): solve the 2x2 mass-matrix system.
    const double xd = x(1), th = x(2), thd = x(3);
    const double s = std::sin(th), c = std::cos(th);
    const double m11 = p.mp + p.mC, m12 = p.mp * p.l * c;
    const double m21 = p.mp * c, m22 = p.mp * p.l;
    const double r1 = u - p.Cc * xd + p.mp * p.l * thd * thd * s;
    const double r2 = -p.Cp / p.l * thd - p.mp * p.g * s;
    const double det = m11 * m22 - m12 * m21;  // = mp l (mC + mp sin^2) > 0
    Vec4 dx;
    dx << xd, (r1 * m22 - m12 * r2) / det, thd, (m11 * r2 - m21 * r1) / det;
    return dx;
}

Vec4 nonlinear_outputs(const CraneParams& p, const Vec4& x) {
    Vec4 y;
    y << x(0) + p.l * std::sin(x(2)), x(1) + p.l * x(3) * std::cos(x(2)), x(3), x(1);
    return y;
}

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
