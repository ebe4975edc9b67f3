#include "crane/sim.hpp"

#include "core/error.hpp"
#include "numerics/dual_qp.hpp"
#include "reference/reference_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace empcc {

Controller online_mpc(const MpQP& qp) {
    return [qp](const Eigen::Vector4d& theta) { return solve_reference_qp(qp, theta).U(0); };
}

namespace {

// The dual QP's answer satisfies the KKT conditions of the QP at (q, r) to tol relative.
bool kkt_holds(const MpQP& qp, const DualQP::Result& s, const Eigen::VectorXd& q, const Eigen::VectorXd& r,
               double tol) {
    if (!s.feasible || (s.lambda.array() < 0).any()) return false;
    const Eigen::VectorXd slack = r - qp.A * s.U;
    if (slack.size() > 0 && -slack.minCoeff() > tol * (1 + r.cwiseAbs().maxCoeff())) return false;
    Eigen::VectorXd grad = qp.H * s.U + q;
    for (std::size_t i = 0; i < s.working.size(); ++i)
        grad += s.lambda(static_cast<Eigen::Index>(i)) * qp.A.row(s.working[i]).transpose();
    return grad.cwiseAbs().maxCoeff() <= tol * (1 + q.cwiseAbs().maxCoeff() + (qp.H * s.U).cwiseAbs().maxCoeff());
}

}  // namespace

double safe_force(double u_min, double u_max) { return std::min(u_max, std::max(u_min, 0.0)); }

double safe_force(const Limits& limits) { return safe_force(limits.u_min, limits.u_max); }

Controller or_safe(Controller c, const Limits& limits, std::shared_ptr<std::atomic<long>> infeasible) {
    return [c = std::move(c), u = safe_force(limits), infeasible](const Eigen::Vector4d& theta) {
        try {
            return c(theta);
        } catch (const Infeasible&) {
            ++*infeasible;
            return u;
        }
    };
}

RopeController or_safe(RopeController c, const Limits& limits, std::shared_ptr<std::atomic<long>> infeasible) {
    return [c = std::move(c), u = safe_force(limits), infeasible](const Eigen::Vector4d& theta, double l) {
        try {
            return c(theta, l);
        } catch (const Infeasible&) {
            ++*infeasible;
            return u;
        }
    };
}

Controller online_mpc_fast(const MpQP& qp) {
    const auto dual = std::make_shared<const DualQP>(qp.H, qp.A);
    return [qp, dual](const Eigen::Vector4d& theta) {
        const Eigen::VectorXd q = qp.f + qp.F * theta, r = qp.b + qp.S * theta;
        const DualQP::Result s = dual->solve(q, r);
        if (kkt_holds(qp, s, q, r, 1e-9)) return s.U(0);
        return solve_reference_qp(qp, theta).U(0);
    };
}

Trajectory simulate(const Plant& plant, const Controller& controller, const Reference& w1, const Vec4& x0,
                    const SimSettings& s) {
    return simulate([&plant](double, const Vec4& x, double u, double h) { return rk4_step(plant, x, u, h); },
                    controller, w1, x0, s);
}

Trajectory simulate(const PlantStep& step, const Controller& controller, const Reference& w1, const Vec4& x0,
                    const SimSettings& s) {
    return simulate(
        step, [&controller](const Eigen::Vector4d& theta, double) { return controller(theta); }, RopeAt(), w1, x0, s);
}

Trajectory simulate(const PlantStep& step, const RopeController& controller, const RopeAt& rope, const Reference& w1,
                    const Vec4& x0, const SimSettings& s) {
    const double ratio = s.Ts / s.dt;
    const long substeps = std::lround(ratio);
    if (!(s.dt > 0) || substeps < 1 || std::abs(ratio - static_cast<double>(substeps)) > 1e-9 * ratio)
        throw InputError("simulation: Ts = " + std::to_string(s.Ts) +
                         " s must be a multiple of the sub-step dt = " + std::to_string(s.dt) + " s");
    if (!(s.t_end > 0)) throw InputError("simulation: t_end = " + std::to_string(s.t_end) + " s must be > 0");
    const long n = std::lround(s.t_end / s.dt);

    Trajectory tr;
    tr.substeps = static_cast<int>(substeps);
    SampledLoop loop(step, x0, substeps, s.dt);
    double u = 0, w = 0;
    const auto record = [&](double t, const Vec4& x) {
        tr.t.push_back(t);
        tr.x.push_back(x);
        tr.u.push_back(u);
        tr.w1.push_back(w);
        if (rope) tr.rope.push_back(rope(t));
    };
    while (loop.i < n) {  // sample, then hold u (ZOH) for one period
        const double t = loop.t();
        w = w1(t);
        u = controller(loop.theta(w), rope ? rope(t).l : std::numeric_limits<double>::quiet_NaN());
        loop.hold(u, std::min(substeps, n - loop.i), record);
    }
    record(loop.t(), loop.x);  // the last entries repeat the final sample
    return tr;
}

ReleaseOvershoot release_overshoot(const Trajectory& tr, const Plant& plant, double t_release) {
    size_t r = 0;
    while (r < tr.t.size() && tr.t[r] < t_release - 1e-12) ++r;
    if (r == tr.t.size()) throw InputError("release at t = " + std::to_string(t_release) + " s is after the run");
    const double y0_release = plant.outputs(tr.x[r])(PayloadPosition);
    ReleaseOvershoot o;
    o.x_release = tr.x[r];
    o.max = 0;
    for (size_t i = r; i < tr.t.size(); ++i)
        o.max = std::max(o.max, plant.outputs(tr.x[i])(PayloadPosition) - y0_release);
    o.final = plant.outputs(tr.x.back())(PayloadPosition) - y0_release;
    return o;
}

ReleaseOvershoot jog_overshoot(const Plant& plant, const Controller& controller, const JogScenario& jog, double Ts) {
    const Trajectory tr =
        simulate(plant, controller, [&jog](double t) { return jog.w1(t); }, Vec4::Zero(), {Ts, jog.t_end, 1e-3});
    return release_overshoot(tr, plant, jog.t_release);
}

}  // namespace empcc
