// The browser console's plant (empcc console): the project's own nonlinear crane (eq. (1),
// crane/model.cpp), its RK4 step and sampling loop (crane/plant.cpp, SampledLoop) and the ZV
// ghost's velocity loop (crane/zv_loop.cpp), compiled to WebAssembly with these exports as the
// only interface. The page calls them once per sample; the rows it gets are those simulate
// records, from the same code with the same arithmetic.
#include "crane/sim.hpp"
#include "crane/zv.hpp"

#include <cmath>
#include <cstdlib>
#include <new>

// The global allocation functions, replaced so that libc++'s (which report failure through
// stderr, a WASI import) stay out of the module: out of memory traps instead.
void* operator new(std::size_t n) {
    void* p = std::malloc(n ? n : 1);
    if (!p) __builtin_trap();
    return p;
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using empcc::Vec4;

constexpr int n_cranes = 2;  // 0: the crane under the generated controller, 1: the ZV ghost
constexpr long max_substeps = 1000;
constexpr int row_size = 9;  // t, x, xdot, theta, thetadot, u, w1, payload position and velocity

struct Crane {
    empcc::Plant plant;
    empcc::SampledLoop loop;
};

// Pointers, constant-initialised: no constructor runs in a module without a start function,
// and no destructor is registered (that would bring exit() and stdio, WASI imports).
Crane* cranes[n_cranes];
empcc::Controller* zv;
double io[16];
double rows[row_size * max_substeps];

bool positive(double v) { return std::isfinite(v) && v > 0; }

Crane* crane(int k) { return k >= 0 && k < n_cranes ? cranes[k] : nullptr; }

void write_row(double* r, const Crane& c, double t, const Vec4& x, double u, double w) {
    const Vec4 y = c.plant.outputs(x);
    const double v[row_size] = {t, x(0), x(1), x(2), x(3), u, w, y(empcc::PayloadPosition), y(empcc::PayloadVelocity)};
    for (int j = 0; j < row_size; ++j) r[j] = v[j];
}

}  // namespace

extern "C" {

double* plant_io() { return io; }
double* plant_rows() { return rows; }

// Crane k at rest at t = 0 with sway angle sway0: 0, or 1 for a parameter out of its range.
int plant_reset(int k, double mC, double mp, double l, double Cc, double Cp, double g, double Ts, double dt,
                double sway0) {
    if (k < 0 || k >= n_cranes) return 1;
    if (!positive(mC) || !positive(mp) || !positive(l) || !positive(g) || !positive(Ts) || !positive(dt)) return 1;
    if (!(std::isfinite(Cc) && Cc >= 0 && std::isfinite(Cp) && Cp >= 0 && std::fabs(sway0) <= 0.5)) return 1;
    const double ratio = Ts / dt;
    const long substeps = std::lround(ratio);  // as simulate() checks Ts against dt
    if (substeps < 1 || substeps > max_substeps || std::fabs(ratio - static_cast<double>(substeps)) > 1e-9 * ratio)
        return 1;
    empcc::CraneParams p;
    p.mC = mC, p.mp = mp, p.l = l, p.Cc = Cc, p.Cp = Cp, p.g = g;
    empcc::Plant plant = empcc::nonlinear_plant(p);
    empcc::PlantStep step = [plant](double, const Vec4& x, double u, double h) { return empcc::rk4_step(plant, x, u, h); };
    delete cranes[k];
    cranes[k] = new Crane{plant, empcc::SampledLoop(step, Vec4(0, 0, sway0, 0), substeps, dt)};
    return 0;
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

}  // extern "C"
