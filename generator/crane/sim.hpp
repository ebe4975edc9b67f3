// Closed-loop simulation of the crane: a continuous plant integrated with RK4 on fine
// sub-steps, a sampled controller whose force is held (ZOH) over each sampling period.
#pragma once
#include "crane/crane_file.hpp"
#include "crane/model.hpp"

#include <atomic>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

namespace empcc {

// A continuous-time plant x' = rhs(x, u) with outputs y = (y0..y3) of section II.
struct Plant {
    std::function<Vec4(const Vec4& x, double u)> rhs;
    std::function<Vec4(const Vec4& x)> outputs;
};

Plant linear_plant(const LinearModel& m);  // x' = A x + B u, y = C x (eqs. 3-6)
Plant nonlinear_plant(const CraneParams& p);  // eq. (1), exact output trigonometry

// theta = (cart velocity, sway angle, sway rate, w1) -> force u0 to apply for one period.
using Controller = std::function<double(const Eigen::Vector4d& theta)>;

// A controller scheduled on the hoist: theta as above and the rope length l [m] measured at the
// same sample -> force u0. An MPC re-formed at l, ZV with its delay from l, a generated family.
using RopeController = std::function<double(const Eigen::Vector4d& theta, double l)>;

// Receding-horizon MPC with the online reference QP: u0 = first move of U.
Controller online_mpc(const MpQP& qp);

// The same MPC, solved by the double dual QP (Goldfarb-Idnani) where its answer passes a KKT
// check (primal rows and stationarity to 1e-9 relative, multipliers >= 0), by the reference
// QP elsewhere: the first move agrees with online_mpc to ~1e-9 u_max at a fraction of the
// cost (CGAL takes 60-80 ms per solve at c = 50).
Controller online_mpc_fast(const MpQP& qp);

// The force a generated controller applies where the MPC has no answer (U_SAFE): 0 clamped into
// the force range.
double safe_force(const Limits& limits);
double safe_force(double u_min, double u_max);  // 0 clamped into [u_min, u_max]
// c answering safe_force(limits) where its QP is infeasible (Infeasible), as the generated
// controllers answer there (NO_REGION): an online MPC run on a plant it was not designed for (a
// rope far from its own) can leave its feasible set. Each such sample is counted in *infeasible.
Controller or_safe(Controller c, const Limits& limits, std::shared_ptr<std::atomic<long>> infeasible);
RopeController or_safe(RopeController c, const Limits& limits, std::shared_ptr<std::atomic<long>> infeasible);

// The operator's velocity reference w1(t), eq. (7).
using Reference = std::function<double(double t)>;

struct SimSettings {
    double Ts = 0.01;  // controller sampling time [s]
    double t_end = 0;  // [s]
    double dt = 1e-3;  // RK4 sub-step [s]; Ts must be an integer multiple of it
};

// Every sub-step from t = 0 to t_end: t[i] = i dt, x[i] the state at t[i], u[i] and w1[i]
// the force and reference held on [t[i], t[i+1]) (the last entries repeat the final sample).
struct Trajectory {
    std::vector<double> t;
    std::vector<Vec4> x;
    std::vector<double> u;
    std::vector<double> w1;
    std::vector<RopeMotion> rope;  // per sub-step on a hoisting plant; empty on a constant rope
    int substeps = 0;  // sub-steps per sampling period: x[k * substeps] is sample k
};

// One classic RK4 step of length h of x' = f(t, x) from time t: the one integrator of the plants.
template <class V, class F>
V rk4(const F& f, double t, const V& x, double h) {
    const V k1 = f(t, x);
    const V k2 = f(t + h / 2, V(x + h / 2 * k1));
    const V k3 = f(t + h / 2, V(x + h / 2 * k2));
    const V k4 = f(t + h, V(x + h * k3));
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

// One classic RK4 step of length h with u held.
Vec4 rk4_step(const Plant& plant, const Vec4& x, double u, double h);

// x(t + h) from x(t) with u held over the step: how simulate advances a plant.
using PlantStep = std::function<Vec4(double t, const Vec4& x, double u, double h)>;

// The sampling loop of simulate(), one period at a time, so that another driver (the browser
// console's plant, targets/wasm/plant.cpp) runs the very same steps: sub-step i at t = i dt, a
// sample every `substeps` sub-steps. No exceptions: it is also compiled to WebAssembly.
struct SampledLoop {
    PlantStep step;
    Vec4 x;
    long substeps = 1;
    double dt = 1e-3;
    long i = 0;  // the current sub-step

    SampledLoop(PlantStep s, const Vec4& x0, long k, double h) : step(std::move(s)), x(x0), substeps(k), dt(h) {}
    double t() const { return static_cast<double>(i) * dt; }
    // theta = (x1, x2, x3, w1) of section III at the current sample.
    Eigen::Vector4d theta(double w) const { return Eigen::Vector4d(x(1), x(2), x(3), w); }
    // u held over `steps` sub-steps (a period but at a run's end): row(t, x) at each before it.
    template <class Row>
    void hold(double u, long steps, Row&& row) {
        for (long j = 0; j < steps; ++j, ++i) {
            const double ti = t();
            row(ti, x);
            x = step(ti, x, u, dt);
        }
    }
};

// The rope at time t (a hoist drive's plan).
using RopeAt = std::function<RopeMotion(double t)>;

// The one sampling loop: samples theta = (x1, x2, x3, w1(t_k)) and the rope length l(t_k) every
// Ts, applies controller(theta, l) until the next sample, and records rope(t) per sub-step. With
// rope empty (a constant rope) the controller sees l = NaN and nothing is recorded. Throws
// InputError on bad settings (Ts not a multiple of dt, t_end <= 0).
Trajectory simulate(const PlantStep& step, const RopeController& controller, const RopeAt& rope, const Reference& w1,
                    const Vec4& x0, const SimSettings& settings);
// The same with a controller blind to the rope, on a constant rope.
Trajectory simulate(const PlantStep& step, const Controller& controller, const Reference& w1, const Vec4& x0,
                    const SimSettings& settings);
// The same with rk4_step on the plant.
Trajectory simulate(const Plant& plant, const Controller& controller, const Reference& w1, const Vec4& x0,
                    const SimSettings& settings);

// The paper's jog (section V), its one definition: the button pressed at 1 s, released at
// 7 s, the run ending at 15 s.
namespace paper_jog {
constexpr double t_press = 1.0, t_release = 7.0, t_end = 15.0;  // [s]
}

// A jog: at rest, button pressed (w1 = alpha) on [t_press, t_release), released afterwards
// (the paper's by default).
struct JogScenario {
    double alpha = 0;
    double t_press = paper_jog::t_press, t_release = paper_jog::t_release, t_end = paper_jog::t_end;
    double w1(double t) const { return t >= t_press && t < t_release ? alpha : 0.0; }
};

// Overshoot after release (section V): integral of the payload velocity from t_release on,
// i.e. the payload position y0 relative to its value at release.
struct ReleaseOvershoot {
    double max = 0;  // over t >= t_release
    double final = 0;  // at the end of the run
    Vec4 x_release;  // state at release, to compare with x0 = (0, alpha, 0, 0) of (19)
};
ReleaseOvershoot release_overshoot(const Trajectory& traj, const Plant& plant, double t_release);

// Runs the jog on the plant under the given controller.
ReleaseOvershoot jog_overshoot(const Plant& plant, const Controller& controller, const JogScenario& jog, double Ts);

}  // namespace empcc
