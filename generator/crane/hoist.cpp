#include "crane/hoist.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace empcc {

namespace {

double sign(double v) { return v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0; }

// The drive's next phase from rope state (l, v) towards the commanded speed vt: its constant
// acceleration, how long it lasts (until the speed is reached, braking must begin, or the rope
// stops at the end of its range; infinite while nothing changes) and the state it ends in.
struct Phase {
    double a, duration, v_end;
    double l_end = std::numeric_limits<double>::quiet_NaN();  // where a braking phase stops
};

Phase next_phase(const HoistSettings& h, double l, double v, double vt) {
    const double inf = std::numeric_limits<double>::infinity();
    const double d = v != 0 ? sign(v) : sign(vt);  // direction of motion, or the one to start in
    if (d == 0) return {0, inf, 0};
    const double room = d > 0 ? h.l_max - l : l - h.l_min;  // rope left ahead
    const double w = std::abs(v), wt = std::max(d * vt, 0.0), a = h.a_max;
    if (w == 0 && room <= 0) return {0, inf, 0};  // at the end of the range, commanded beyond it
    const double braking = w * w / (2 * a);
    // Rounding leaves the braking point a few ulps off: within 1e-12 of it, brake.
    if (braking >= room - 1e-12 * (1 + std::abs(l))) return {-d * a, w / a, 0, d > 0 ? h.l_max : h.l_min};
    if (w < wt) {  // speed up until wt, or until the rest of the range is just the braking distance
        const double to_speed = (wt - w) / a, to_brake = (std::sqrt(w * w / 2 + a * room) - w) / a;
        return to_speed <= to_brake ? Phase{d * a, to_speed, d * wt} : Phase{d * a, to_brake, d * (w + a * to_brake)};
    }
    if (w > wt) return {-d * a, (w - wt) / a, d * wt};
    return {0, (room - braking) / w, v};  // cruise to the braking point
}

}  // namespace

HoistDrive::HoistDrive(const HoistSettings& h, double l0, const std::vector<HoistCommand>& commands, double t_end)
    : limits_(h) {
    if (!(l0 >= h.l_min && l0 <= h.l_max))
        raise_input("hoist: the initial rope length " + std::to_string(l0) + " m is outside [l_min, l_max]");
    double t = 0, l = l0, v = 0, vt = 0;
    std::size_t next = 0;  // the next command to take
    for (int guard = 0; t < t_end; ++guard) {
        if (guard > 1000000) raise_logic("hoist: the drive's plan does not advance");
        while (next < commands.size() && commands[next].t <= t)
            vt = std::clamp(commands[next++].speed, -h.v_max, h.v_max);
        const double t_next = std::min(t_end, next < commands.size() ? commands[next].t : t_end);
        const Phase ph = next_phase(h, l, v, vt);
        const double dt = std::min(ph.duration, t_next - t);
        segments_.push_back({t, l, v, ph.a});
        l = std::clamp(l + v * dt + ph.a * dt * dt / 2, h.l_min, h.l_max);
        v += ph.a * dt;
        if (dt == ph.duration) {  // the phase ran out: its end state exactly, not rounded
            v = ph.v_end;
            if (!std::isnan(ph.l_end)) l = ph.l_end;
        }
        t += dt;
    }
    if (segments_.empty()) segments_.push_back({0, l0, 0, 0});
}

RopeMotion HoistDrive::at(double t, double t_segment) const {
    const auto after = std::upper_bound(segments_.begin(), segments_.end(), t_segment,
                                        [](double x, const Segment& s) { return x < s.t0; });
    const Segment& s = after == segments_.begin() ? segments_.front() : *(after - 1);
    const double tau = t - s.t0;
    return {s.l0 + s.v0 * tau + s.a * tau * tau / 2, s.v0 + s.a * tau, s.a};
}

double hoist_force(const CraneParams& p, const Vec4& x, double u, const RopeMotion& r) {
    const double xdd = hoisting_rhs(p, x, u, r)(1), th = x(2), thd = x(3);
    return p.mp * (r.a + xdd * std::sin(th) - r.l * thd * thd - p.g * std::cos(th));
}

double crane_energy(const CraneParams& p, const Vec4& x, const RopeMotion& r) {
    const double xd = x(1), th = x(2), thd = x(3), l = r.l;
    const double vx = xd + r.v * std::sin(th) + l * thd * std::cos(th);  // payload velocity
    const double vy = -r.v * std::cos(th) + l * thd * std::sin(th);
    return p.mC * xd * xd / 2 + p.mp * (vx * vx + vy * vy) / 2 - p.mp * p.g * l * std::cos(th);
}

Vec4 hoisting_step(const HoistingPlant& plant, double t, const Vec4& x, double u, double h) {
    const double mid = t + h / 2;
    return rk4([&](double ti, const Vec4& xi) { return hoisting_rhs(plant.crane, xi, u, plant.drive.at(ti, mid)); }, t,
               x, h);
}

Trajectory simulate(const HoistingPlant& plant, const RopeController& controller, const Reference& w1, const Vec4& x0,
                    const SimSettings& settings) {
    return simulate([&plant](double t, const Vec4& x, double u, double h) { return hoisting_step(plant, t, x, u, h); },
                    controller, [&plant](double t) { return plant.drive.at(t); }, w1, x0, settings);
}

Trajectory simulate(const HoistingPlant& plant, const Controller& controller, const Reference& w1, const Vec4& x0,
                    const SimSettings& settings) {
    return simulate(
        plant, [&controller](const Eigen::Vector4d& theta, double) { return controller(theta); }, w1, x0, settings);
}

}  // namespace empcc
