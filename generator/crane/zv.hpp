// Zero-Vibration input shaping (Singer & Seering 1990), the industrial baseline of section V:
// the operator's reference is convolved with two impulses and drives the cart through a
// velocity loop.
#pragma once
#include "crane/crane_file.hpp"
#include "crane/sim.hpp"

namespace empcc {

// An oscillatory mode: poles -zeta wn +- i wd.
struct SwayMode {
    double wn = 0;  // undamped natural frequency [rad/s]
    double zeta = 0;  // damping ratio
    double wd() const;  // damped frequency wn sqrt(1 - zeta^2) [rad/s]
};

// Two impulses: A1 at 0 and A2 at T2 = pi / wd (half a damped period), A1 + A2 = 1,
// A1 = 1 / (1 + K), A2 = K / (1 + K), K = exp(-zeta pi / sqrt(1 - zeta^2)).
struct ZVShaper {
    double A1 = 1, A2 = 0, T2 = 0;
};
ZVShaper zv_shaper(const SwayMode& mode);

// The cart velocity loop the shaped reference drives (a drive's inner loop, sampled at Ts):
// u = Cc v_ref + m / tau (v_ref - xdot), saturated to [u_min, u_max], with the reference
// clamped to [xdot_min, xdot_max]. The feed-forward Cc v_ref holds the cruise without an
// integrator (with a wrong Cc the cruise is off by (Cc' - Cc) / (Cc' + m / tau), 1% for the
// paper's errors). m = mC + mp and tau = 0.1 s: a loop ~4x faster than the sway that
// saturates the force only briefly on the paper's crane; ZV's cancellation needs linearity:
// after the paper's jog tau = 0.05 s left 0.0027 rad of sway, tau = 0.1 s 0.0018 rad.
struct VelocityLoop {
    double Cc = 0, mass = 0, tau = 0.1;
    Limits limits;
    double force(double v_ref, double xdot) const;
};
VelocityLoop velocity_loop(const CraneProblem& model);

// The sway mode of the cart under its velocity loop: the complex pole pair of the sampled
// closed loop x+ = (Ad - Bd k e2') x of the controller's ZOH model (k = mass / tau), mapped
// to continuous time by s = ln(z) / Ts. The loop is stiff, not rigid: the cart still gives
// way to the rope force, which damps the sway. On the paper's crane (tau = 0.1 s): wn =
// 2.5690 rad/s, zeta = 0.0257, where the pendulum alone has sqrt(g / l) = 2.5573 rad/s and
// zeta = 0.0009 from Cp; after the paper's jog on the nonlinear crane a shaper designed for
// the pendulum alone left 0.0140 rad of sway, this one 0.0018 rad.
// NumericalError unless there is exactly one such pair.
SwayMode closed_loop_sway_mode(const CraneProblem& model, const VelocityLoop& loop, double Ts);

// A velocity loop driven by the shaped reference, for simulate(): it sees what the MPC sees,
// theta = (cart velocity, sway angle, sway rate, w1) once per period Ts, keeps the past
// samples of w1 and applies the second impulse at T2 = (n + f) Ts split over samples n and
// n + 1 (weights 1 - f, f: a fractional delay, second-order accurate in wd Ts). Stateful:
// one instance per run, w1 = 0 before its first sample. ZVShaper{} (A1 = 1) is the
// unshaped loop.
Controller shaped_velocity_controller(const VelocityLoop& loop, const ZVShaper& shaper, double Ts);

// The ZV baseline designed from the controller's model: velocity_loop(model) and the shaper
// of its closed_loop_sway_mode.
Controller zv_controller(const CraneProblem& model, double Ts);

// ZV shaping scheduled on the rope length: each change of w1 enters through its own two
// impulses, those of the shaper designed at the rope length measured at the sample the change
// enters (closed_loop_sway_mode of at_rope_length(model, l) under velocity_loop(model)). An
// impulse pair is not re-timed once issued: its second impulse is to cancel the sway its first
// one started, at the period the rope had then; splitting it as the rope moves would leave
// neither half cancelling anything. The fractional delay as in shaped_velocity_controller; with a
// constant rope this is zv_controller to rounding. Stateful: one instance per run.
RopeController scheduled_zv_controller(const CraneProblem& model, double Ts);

}  // namespace empcc
