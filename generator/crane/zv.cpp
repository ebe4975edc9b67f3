#include "crane/zv.hpp"

#include "core/error.hpp"
#include "crane/model.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <deque>
#include <memory>
#include <vector>

namespace empcc {

double SwayMode::wd() const { return wn * std::sqrt(1 - zeta * zeta); }

ZVShaper zv_shaper(const SwayMode& mode) {
    const double K = std::exp(-mode.zeta * M_PI / std::sqrt(1 - mode.zeta * mode.zeta));
    return {1 / (1 + K), K / (1 + K), M_PI / mode.wd()};
}

VelocityLoop velocity_loop(const CraneProblem& model) {
    VelocityLoop loop;
    loop.Cc = model.crane.Cc;
    loop.mass = model.crane.mC + model.crane.mp;
    loop.limits = model.limits;
    return loop;
}

SwayMode closed_loop_sway_mode(const CraneProblem& model, const VelocityLoop& loop, double Ts) {
    const DiscreteModel d = discretise_zoh(linearise(model.crane), Ts);
    Mat4 Acl = d.Ad;
    Acl.col(1) -= d.Bd * (loop.mass / loop.tau);
    const Eigen::Vector4cd z = Acl.eigenvalues();
    std::vector<std::complex<double>> pairs;
    for (int i = 0; i < 4; ++i)
        if (z(i).imag() > 1e-12) pairs.push_back(std::log(z(i)) / Ts);
    if (pairs.size() != 1)
        raise_numerical("ZV shaper: the cart under its velocity loop has " + std::to_string(pairs.size()) +
                        " oscillatory modes, expected one (the sway)");
    SwayMode m;
    m.wn = std::abs(pairs[0]);
    m.zeta = -pairs[0].real() / m.wn;
    if (!(m.zeta > -1 && m.zeta < 1))
        raise_numerical("ZV shaper: sway damping ratio " + std::to_string(m.zeta) + " out of (-1, 1)");
    return m;
}

namespace {

// A change of the reference whose second impulse is still to come (in part).
struct PendingStep {
    double delta, A2;  // the change of w1 and the second impulse's weight
    std::size_t n;  // the second impulse at (n + f) Ts after the change, split over n and n + 1
    double f;
    std::size_t age = 0;  // samples since the change
    // The part of delta A2 not yet delivered at this sample.
    double held_back() const { return delta * A2 * (age < n ? 1 : age == n ? f : 0); }
};

}  // namespace

RopeController scheduled_zv_controller(const CraneProblem& model, double Ts) {
    const VelocityLoop loop = velocity_loop(model);
    struct State {
        double w = 0;  // the reference of the last sample (0 before the run)
        std::vector<PendingStep> pending;
    };
    const auto st = std::make_shared<State>();
    return [model, loop, Ts, st](const Eigen::Vector4d& theta, double l) {
        if (theta(3) != st->w) {
            const ZVShaper z = zv_shaper(closed_loop_sway_mode(at_rope_length(model, l), loop, Ts));
            const double delay = z.T2 / Ts, n = std::floor(delay);
            st->pending.push_back({theta(3) - st->w, z.A2, static_cast<std::size_t>(n), delay - n});
            st->w = theta(3);
        }
        double held_back = 0;
        for (PendingStep& s : st->pending) held_back += s.held_back(), ++s.age;
        st->pending.erase(
            std::remove_if(st->pending.begin(), st->pending.end(), [](const PendingStep& s) { return s.age > s.n; }),
            st->pending.end());
        return loop.force(st->w - held_back, theta(0));
    };
}

Controller zv_controller(const CraneProblem& model, double Ts) {
    const VelocityLoop loop = velocity_loop(model);
    return shaped_velocity_controller(loop, zv_shaper(closed_loop_sway_mode(model, loop, Ts)), Ts);
}

}  // namespace empcc
