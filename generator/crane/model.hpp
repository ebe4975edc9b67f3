// Crane model: the nonlinear dynamics of eq. (1), the linearisation (2)-(6) and its
// zero-order-hold discretisation. State x_ss = (x, xdot, theta, thetadot).
#pragma once
#include "crane/crane_file.hpp"
#include <Eigen/Dense>

namespace empcc {

using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;

// Output rows of C, eq. (6).
enum Output : int { PayloadPosition = 0, PayloadVelocity = 1, SwayRate = 2, CartVelocity = 3 };

// Continuous-time linear model x' = A x + B u, y = C x (eqs. 3-6).
struct LinearModel {
    Mat4 A;
    Vec4 B;
    Mat4 C;  // rows C0..C3: payload position, payload velocity, sway rate, cart velocity
};

// Discrete-time model x(k+1) = Ad x(k) + Bd u(k), y = C x, at sampling time Ts.
struct DiscreteModel {
    Mat4 Ad;
    Vec4 Bd;
    Mat4 C;
    double Ts = 0;
};

// Eqs. (3)-(6) derived from the small-angle model (2). A(2,4) = Cp/(l mC): the paper
// prints Cp/mC, but eliminating thetaddot from (2) gives the extra 1/l.
LinearModel linearise(const CraneParams& p);

// The rope at one instant: length l [m], speed l' [m/s] and acceleration l'' [m/s^2]; a positive
// speed lengthens the rope (lowers the load).
struct RopeMotion {
    double l = 0, v = 0, a = 0;
};

// d/dt (x, x', theta, theta') of the nonlinear crane with the rope moving as r: the
// Euler-Lagrange equations in x and theta (design.md section 1, "Hoisting"); p.l is not used.
Vec4 hoisting_rhs(const CraneParams& p, const Vec4& x, double u, const RopeMotion& r);

// The outputs y0..y3 of section II at the current rope length (y1 includes l' sin theta).
Vec4 hoisting_outputs(const Vec4& x, const RopeMotion& r);

// Right-hand side of the nonlinear model (1), the rope fixed at p.l: d/dt (x, xdot, theta, thetadot).
Vec4 nonlinear_rhs(const CraneParams& p, const Vec4& x, double u);

// Outputs of the nonlinear model (exact trigonometry, section II list (i)-(iv)).
Vec4 nonlinear_outputs(const CraneParams& p, const Vec4& x);

// Exact zero-order hold: exp([[A, B], [0, 0]] Ts) = [[Ad, Bd], [0, 1]].
DiscreteModel discretise_zoh(const LinearModel& m, double Ts);

// Forward Euler (Ad = I + A Ts, Bd = B Ts); only for studying how the choice moves alpha.
DiscreteModel discretise_euler(const LinearModel& m, double Ts);

}  // namespace empcc
