// The plants of sim.hpp and their integrator, apart from sim.cpp's online MPC: no solver and no
// exceptions, so that the browser console's plant (targets/wasm) compiles this very code.
#include "crane/sim.hpp"

namespace empcc {

Plant linear_plant(const LinearModel& m) {
    return {[m](const Vec4& x, double u) -> Vec4 { return m.A * x + m.B * u; },
            [m](const Vec4& x) -> Vec4 { return m.C * x; }};
}

Plant nonlinear_plant(const CraneParams& p) {
    return {[p](const Vec4& x, double u) { return nonlinear_rhs(p, x, u); },
            [p](const Vec4& x) { return nonlinear_outputs(p, x); }};
}

Vec4 rk4_step(const Plant& plant, const Vec4& x, double u, double h) {
    return rk4([&](double, const Vec4& xi) { return plant.rhs(xi, u); }, 0.0, x, h);
}

}  // namespace empcc
