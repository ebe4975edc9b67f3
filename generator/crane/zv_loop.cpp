// The ZV baseline as it runs (the velocity loop and the shaped reference), apart from its design
// in zv.cpp: no exceptions, so that the browser console's ghost crane (targets/wasm) compiles
// this very code.
#include "crane/zv.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>

namespace empcc {

double VelocityLoop::force(double v_ref, double xdot) const {
    const double v = std::clamp(v_ref, limits.xdot_min, limits.xdot_max);
    return std::clamp(Cc * v + mass / tau * (v - xdot), limits.u_min, limits.u_max);
}

Controller shaped_velocity_controller(const VelocityLoop& loop, const ZVShaper& shaper, double Ts) {
    const double delay = shaper.T2 / Ts;
    const auto n = static_cast<std::size_t>(std::floor(delay));
    const double f = delay - static_cast<double>(n);
    // past[j] = w1 j samples ago (j = 0 .. n + 1), zero before the run.
    auto past = std::make_shared<std::deque<double>>(n + 2, 0.0);
    return [loop, shaper, n, f, past](const Eigen::Vector4d& theta) {
        past->pop_back();
        past->push_front(theta(3));
        const double shaped = shaper.A1 * (*past)[0] + shaper.A2 * ((1 - f) * (*past)[n] + f * (*past)[n + 1]);
        return loop.force(shaped, theta(0));
    };
}

}  // namespace empcc
