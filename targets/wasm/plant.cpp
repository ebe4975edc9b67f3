// The browser console's plant (empcc console): the project's own nonlinear crane (eq. (1),
// crane/model.cpp), its RK4 step and sampling loop (crane/plant.cpp, SampledLoop), the hoist
// drive (crane/hoist.cpp), the ZV ghost (crane/zv_loop.cpp, zv.cpp) and alpha(l)
// (crane/schedule_curve.cpp), compiled to WebAssembly with these exports as the only interface.
// The page calls them once per sample; the rows it gets are those simulate records, from the
// same code with the same arithmetic.
#include "core/error.hpp"
#include "crane/hoist.hpp"
#include "crane/schedule.hpp"
#include "crane/sim.hpp"
#include "crane/zv.hpp"

#include <cmath>
#include <cstdlib>
#include <new>
#include <optional>
#include <vector>

#include <wasi/api.h>

// The global allocation functions, replaced so that libc++'s (which report failure through
// stderr, a WASI import) stay out of the module: out of memory traps instead.
void* operator new(std::size_t n) {
    void* p = std::malloc(n ? n : 1);
    if (!p) __builtin_trap();
    return p;
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

// The WASI calls of wasi-libc's stdio (libc++ reaches it through its error paths, e.g. what
// std::to_string's string needs when it cannot grow), answered here so that the module imports
// nothing: there is no file to write, every call fails with EBADF.
extern "C" {
__wasi_errno_t __wasi_fd_write(__wasi_fd_t, const __wasi_ciovec_t*, size_t, __wasi_size_t*) { return __WASI_ERRNO_BADF; }
__wasi_errno_t __wasi_fd_close(__wasi_fd_t) { return __WASI_ERRNO_BADF; }
__wasi_errno_t __wasi_fd_seek(__wasi_fd_t, __wasi_filedelta_t, __wasi_whence_t, __wasi_filesize_t*) {
    return __WASI_ERRNO_BADF;
}
}

// Without exceptions a failure the host would report traps (the page shows the module's error);
// the page's arguments are checked first, so none is expected.
namespace empcc {
void raise_input(const std::string&) { __builtin_trap(); }
void raise_numerical(const std::string&) { __builtin_trap(); }
void raise_logic(const std::string&) { __builtin_trap(); }
}  // namespace empcc

namespace {

using empcc::Vec4;

constexpr int n_cranes = 2;  // 0: the crane under the generated controller, 1: the ZV ghost
constexpr long max_substeps = 1000;
// t, x, xdot, theta, thetadot, u, w1, payload position and velocity, rope length: simulate's CSV
// columns but the overshoot
constexpr int row_size = 10;
constexpr double plan_seconds = 1e7;  // the hoist drive's plan: past any session at the page
constexpr std::size_t max_knots = 4096;

// A crane on a constant rope (hoisting empty) or with its hoist drive, whose plan grows with
// each command as simulate's plan of the whole script would have it.
struct Crane {
    empcc::Plant plant;
    std::optional<empcc::HoistingPlant> hoisting;
    empcc::HoistSettings hoist;
    double l0 = 0;
    std::vector<empcc::HoistCommand> commands;
    empcc::SampledLoop loop;
    double plant_l = 0;  // the constant rope's length

    empcc::RopeMotion rope(double t) const { return hoisting ? hoisting->drive.at(t) : empcc::RopeMotion{plant_l, 0, 0}; }
};

// Pointers, constant-initialised: no constructor runs in a module without a start function,
// and no destructor is registered (that would bring exit() and stdio, WASI imports).
Crane* cranes[n_cranes];
empcc::Controller* zv;
empcc::RopeController* zv_rope;
empcc::AlphaSchedule* schedule;
double io[16];
double rows[row_size * max_substeps];
double knots[2 * max_knots];

bool positive(double v) { return std::isfinite(v) && v > 0; }

Crane* crane(int k) { return k >= 0 && k < n_cranes ? cranes[k] : nullptr; }

void write_row(double* r, const Crane& c, double t, const Vec4& x, double u, double w) {
    const empcc::RopeMotion m = c.rope(t);
    const Vec4 y = c.hoisting ? empcc::hoisting_outputs(x, m) : c.plant.outputs(x);
    const double v[row_size] = {t,    x(0), x(1), x(2), x(3), u, w, y(empcc::PayloadPosition), y(empcc::PayloadVelocity),
                                m.l};
    for (int j = 0; j < row_size; ++j) r[j] = v[j];
}

// The checks of plant_reset and plant_reset_hoist; substeps = Ts / dt.
bool valid(double mC, double mp, double l, double Cc, double Cp, double g, double Ts, double dt, double sway0,
           long& substeps) {
    if (!positive(mC) || !positive(mp) || !positive(l) || !positive(g) || !positive(Ts) || !positive(dt)) return false;
    if (!(std::isfinite(Cc) && Cc >= 0 && std::isfinite(Cp) && Cp >= 0 && std::fabs(sway0) <= 0.5)) return false;
    const double ratio = Ts / dt;
    substeps = std::lround(ratio);  // as simulate() checks Ts against dt
    return substeps >= 1 && substeps <= max_substeps && std::fabs(ratio - static_cast<double>(substeps)) <= 1e-9 * ratio;
}

empcc::CraneParams params(double mC, double mp, double l, double Cc, double Cp, double g) {
    empcc::CraneParams p;
    p.mC = mC, p.mp = mp, p.l = l, p.Cc = Cc, p.Cp = Cp, p.g = g;
    return p;
}

empcc::CraneProblem problem(const empcc::CraneParams& p, double u_min, double u_max, double xdot_min,
                            double xdot_max, double Ts) {
    empcc::CraneProblem pb;
    pb.crane = p;
    pb.limits.u_min = u_min, pb.limits.u_max = u_max, pb.limits.xdot_min = xdot_min, pb.limits.xdot_max = xdot_max;
    pb.mpc.Ts = Ts;
    return pb;
}

bool limits_ok(double u_min, double u_max, double xdot_min, double xdot_max) {
    return std::isfinite(u_min) && std::isfinite(u_max) && std::isfinite(xdot_min) && std::isfinite(xdot_max) &&
           u_min < 0 && 0 < u_max && xdot_min < 0 && 0 < xdot_max;
}

}  // namespace

extern "C" {

double* plant_io() { return io; }
double* plant_rows() { return rows; }

// Crane k at rest at t = 0 with sway angle sway0: 0, or 1 for a parameter out of its range.
int plant_reset(int k, double mC, double mp, double l, double Cc, double Cp, double g, double Ts, double dt,
                double sway0) {
    long substeps = 0;
    if (k < 0 || k >= n_cranes || !valid(mC, mp, l, Cc, Cp, g, Ts, dt, sway0, substeps)) return 1;
    const empcc::Plant plant = empcc::nonlinear_plant(params(mC, mp, l, Cc, Cp, g));
    empcc::PlantStep step = [plant](double, const Vec4& x, double u, double h) { return empcc::rk4_step(plant, x, u, h); };
    delete cranes[k];
    cranes[k] = new Crane{plant, std::nullopt, {}, l, {}, empcc::SampledLoop(step, Vec4(0, 0, sway0, 0), substeps, dt), l};
    return 0;
}

// Crane k on its hoist, the rope at rest at length l0 in [l_min, l_max], no command yet.
int plant_reset_hoist(int k, double mC, double mp, double l0, double Cc, double Cp, double g, double Ts, double dt,
                      double sway0, double l_min, double l_max, double v_max, double a_max) {
    long substeps = 0;
    if (k < 0 || k >= n_cranes || !valid(mC, mp, l0, Cc, Cp, g, Ts, dt, sway0, substeps)) return 1;
    if (!(positive(l_min) && std::isfinite(l_max) && l_min < l_max && l0 >= l_min && l0 <= l_max && positive(v_max) &&
          positive(a_max)))
        return 1;
    empcc::HoistSettings h;
    h.l_min = l_min, h.l_max = l_max, h.v_max = v_max, h.a_max = a_max;
    delete cranes[k];
    cranes[k] = new Crane{{}, std::nullopt, h, l0, {}, empcc::SampledLoop({}, Vec4(0, 0, sway0, 0), substeps, dt), l0};
    Crane& c = *cranes[k];
    c.hoisting.emplace(empcc::HoistingPlant{params(mC, mp, l0, Cc, Cp, g), empcc::HoistDrive(h, l0, {}, plan_seconds)});
    const empcc::HoistingPlant* plant = &*c.hoisting;  // stays put: the crane is on the heap
    c.loop.step = [plant](double t, const Vec4& x, double u, double hs) { return empcc::hoisting_step(*plant, t, x, u, hs); };
    return 0;
}

// A hoist command of crane k from its current sample on (direction * v_max; +1 lengthens the
// rope): the drive planned again with every command so far, which before this sample is the plan
// it had. 0, or 1 when k has no hoist or t is not its current time or not after the last command.
int plant_hoist(int k, double t, int direction) {
    Crane* c = crane(k);
    if (!c || !c->hoisting || t != c->loop.t() || direction < -1 || direction > 1) return 1;
    if (!c->commands.empty() && !(t > c->commands.back().t)) return 1;
    c->commands.push_back({t, direction * c->hoist.v_max});
    c->hoisting->drive = empcc::HoistDrive(c->hoist, c->l0, c->commands, plan_seconds);
    return 0;
}

// The rope length of crane k at its current instant.
double plant_rope(int k) {
    const Crane* c = crane(k);
    return c ? c->rope(c->loop.t()).l : 0.0;
}

// theta of crane k at its current sample into io[0..3].
void plant_theta(int k, double w) {
    const Crane* c = crane(k);
    if (!c) return;
    const Eigen::Vector4d th = c->loop.theta(w);
    for (int j = 0; j < 4; ++j) io[j] = th(j);
}

// u and w held for one period of crane k: its rows, one per sub-step, into rows; their number.
int plant_hold(int k, double u, double w) {
    Crane* c = crane(k);
    if (!c) return 0;
    long n = 0;
    c->loop.hold(u, c->loop.substeps, [&](double t, const Vec4& x) { write_row(rows + row_size * n++, *c, t, x, u, w); });
    return static_cast<int>(n);
}

// The row at crane k's current instant (a run's last, repeating the last sample's u and w).
void plant_final_row(int k, double u, double w) {
    const Crane* c = crane(k);
    if (c) write_row(rows, *c, c->loop.t(), c->loop.x, u, w);
}

// The ZV ghost's controller: the loop and shaper simulate's zv designs (crane/zv.hpp), run here.
int zv_reset(double Cc, double mass, double tau, double u_min, double u_max, double xdot_min, double xdot_max,
             double A1, double A2, double T2, double Ts) {
    if (!positive(mass) || !positive(tau) || !positive(Ts) || !(u_min <= 0 && 0 <= u_max) ||
        !(xdot_min <= 0 && 0 <= xdot_max) || !std::isfinite(A1) || !std::isfinite(A2) || !(T2 >= 0 && T2 < 1e3))
        return 1;
    empcc::VelocityLoop loop;
    loop.Cc = Cc, loop.mass = mass, loop.tau = tau;
    loop.limits.u_min = u_min, loop.limits.u_max = u_max, loop.limits.xdot_min = xdot_min,
    loop.limits.xdot_max = xdot_max;
    empcc::ZVShaper shaper;
    shaper.A1 = A1, shaper.A2 = A2, shaper.T2 = T2;
    delete zv;
    zv = new empcc::Controller(empcc::shaped_velocity_controller(loop, shaper, Ts));
    return 0;
}

double zv_force(double v, double theta, double thetadot, double w) {
    return zv ? (*zv)(Eigen::Vector4d(v, theta, thetadot, w)) : 0.0;
}

// The ZV ghost on a hoist: each change of w1 shaped at the rope length it enters at, as
// simulate's hoisting zv (scheduled_zv_controller of the crane).
int zv_reset_hoist(double mC, double mp, double l, double Cc, double Cp, double g, double u_min, double u_max,
                   double xdot_min, double xdot_max, double Ts) {
    long substeps = 0;
    if (!valid(mC, mp, l, Cc, Cp, g, Ts, Ts, 0, substeps) || !limits_ok(u_min, u_max, xdot_min, xdot_max)) return 1;
    delete zv_rope;
    zv_rope = new empcc::RopeController(
        empcc::scheduled_zv_controller(problem(params(mC, mp, l, Cc, Cp, g), u_min, u_max, xdot_min, xdot_max, Ts), Ts));
    return 0;
}

double zv_force_rope(double v, double theta, double thetadot, double w, double l) {
    return zv_rope && positive(l) ? (*zv_rope)(Eigen::Vector4d(v, theta, thetadot, w), l) : 0.0;
}

// alpha(l) of the ZV ghost on a hoist: n knots (l then alpha) written into the buffer, then built.
double* alpha_schedule_buffer(int n) { return n >= 2 && static_cast<std::size_t>(n) <= max_knots ? knots : nullptr; }

int alpha_schedule_build(int n) {
    if (n < 2 || static_cast<std::size_t>(n) > max_knots) return 1;
    std::vector<double> l(knots, knots + n), a(knots + n, knots + 2 * n);
    for (int i = 0; i < n; ++i)
        if (!positive(l[static_cast<std::size_t>(i)]) || !positive(a[static_cast<std::size_t>(i)]) ||
            (i > 0 && !(l[static_cast<std::size_t>(i)] > l[static_cast<std::size_t>(i) - 1])))
            return 1;
    delete schedule;
    schedule = new empcc::AlphaSchedule(std::move(l), std::move(a));
    return 0;
}

double alpha_schedule_at(double l) { return schedule ? schedule->at(l) : 0.0; }

}  // extern "C"
