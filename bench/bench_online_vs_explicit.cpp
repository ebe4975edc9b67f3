// Per control step, the explicit controller against solving the same QP online, on this host
// in one run: the generated C (compiled and loaded as empcc verify does), the engine's
// double-precision dual active-set QP (the fast online alternative) and the exact reference QP
// (CGAL), at the theta the paper's jog visits (forward and mirrored, nonlinear crane, the dual
// QP as the online MPC in the loop) and at uniform points of the box.
//
//   bench_online_vs_explicit FILE [--explicit DIR] [--min-time S] [--reference-calls N]
//   bench_online_vs_explicit FILE --save-points P [--set jog|box]   (those theta to P, then exit)
//   bench_online_vs_explicit FILE [--explicit DIR] --load-points P --mode explicit|dual|reference --calls N
// The last form makes only N calls of one kind, inside bench_calls(), for
// valgrind --tool=callgrind --toggle-collect='*bench_calls*' (callgrind_online_vs_explicit.sh).
#include "crane/alpha.hpp"
#include "crane/crane_file.hpp"
#include "numerics/dual_qp.hpp"
#include "core/error.hpp"
#include "tools/native.hpp"
#include "crane/qp.hpp"
#include "reference/reference_qp.hpp"
#include "tools/verify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iomanip>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

using namespace empcc;

namespace {

using Clock = std::chrono::steady_clock;
using Call = std::function<double(const Eigen::VectorXd&)>;  // u0 at theta

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The online alternative: the dual active-set QP at theta.
DualQP::Result dual_solve(const DualQP& dual, const MpQP& qp, const Eigen::VectorXd& theta) {
    DualQP::Result r = dual.solve(qp.f + qp.F * theta, qp.b + qp.S * theta);
    if (!r.feasible) throw NumericalError("dual QP: infeasible along the closed loop");
    return r;
}

// Call i of n: the points spread evenly over the trajectory (all of them when n >= their number).
const Eigen::VectorXd& spread(const std::vector<Eigen::VectorXd>& points, long n, long i) {
    const std::size_t stride = std::max<std::size_t>(1, points.size() / static_cast<std::size_t>(n));
    return points[(static_cast<std::size_t>(i) * stride) % points.size()];
}

// n calls; not inlined, so that callgrind can count only these.
__attribute__((noinline)) double bench_calls(const Call& call, const std::vector<Eigen::VectorXd>& points, long n) {
    double sum = 0;  // used, so the calls cannot be dropped
    for (long i = 0; i < n; ++i) sum += call(spread(points, n, i));
    return sum;
}

struct Timing {
    long calls = 0;
    double mean = 0;  // seconds per call
    std::optional<double> max;  // slowest single call, where a call is long enough to time
};

// Whole passes of n calls until min_time has elapsed (the mean), then, if per_call, one
// pass timing each call (the max).
Timing time_calls(const Call& call, const std::vector<Eigen::VectorXd>& points, long n, double min_time,
                  bool per_call) {
    Timing t;
    const Clock::time_point t0 = Clock::now();
    do {
        bench_calls(call, points, n);
        t.calls += n;
    } while (seconds_since(t0) < min_time);
    t.mean = seconds_since(t0) / static_cast<double>(t.calls);
    if (per_call) {
        double worst = 0;
        for (long i = 0; i < n; ++i) {
            const Eigen::VectorXd& th = spread(points, n, i);
            const Clock::time_point c0 = Clock::now();
            call(th);
            worst = std::max(worst, seconds_since(c0));
        }
        t.max = worst;
    }
    return t;
}

std::string duration(double s) {
    char buf[32];
    if (s < 1e-6)
        std::snprintf(buf, sizeof buf, "%.1f ns", s * 1e9);
    else if (s < 1e-3)
        std::snprintf(buf, sizeof buf, "%.2f us", s * 1e6);
    else
        std::snprintf(buf, sizeof buf, "%.2f ms", s * 1e3);
    return buf;
}

struct Args {
    std::string file, explicit_dir, mode, save, load, set = "jog";
    long calls = 0, reference_calls = 100;
    double min_time = 1.0;
};

Args parse(int argc, char** argv) {
    Args a;
    if (argc < 2)
        throw InputError(
            "usage: bench_online_vs_explicit FILE [--explicit DIR] [--min-time S] [--reference-calls N]"
            " [--save-points P [--set jog|box]] [--load-points P --mode explicit|dual|reference"
            " --calls N]");
    a.file = argv[1];
    for (int i = 2; i < argc; ++i) {
        const std::string opt = argv[i];
        if (i + 1 >= argc) throw InputError(opt + ": value missing");
        const std::string v = argv[++i];
        if (opt == "--explicit")
            a.explicit_dir = v;
        else if (opt == "--mode")
            a.mode = v;
        else if (opt == "--save-points")
            a.save = v;
        else if (opt == "--set")
            a.set = v;
        else if (opt == "--load-points")
            a.load = v;
        else if (opt == "--calls")
            a.calls = std::stol(v);
        else if (opt == "--reference-calls")
            a.reference_calls = std::stol(v);
        else if (opt == "--min-time")
            a.min_time = std::stod(v);
        else
            throw InputError(opt + ": unknown option");
    }
    if (!a.mode.empty() && (a.load.empty() || a.calls < 1))
        throw InputError("--mode " + a.mode + ": needs --load-points P and --calls N >= 1");
    if (a.reference_calls < 1) throw InputError("--reference-calls must be >= 1");
    if (a.set != "jog" && a.set != "box") throw InputError("--set " + a.set + ": must be jog or box");
    return a;
}

std::vector<Eigen::VectorXd> read_points(const std::string& path) {
    std::ifstream f(path);
    if (!f) throw InputError(path + ": cannot open");
    std::vector<Eigen::VectorXd> pts;
    for (Eigen::Vector4d th; f >> th(0) >> th(1) >> th(2) >> th(3);) pts.push_back(th);
    if (pts.empty()) throw InputError(path + ": no points");
    return pts;
}

int run(const Args& a) {
    const CraneProblem pb = load_crane_problem(a.file);
    const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    const DualQP dual(qp.H, qp.A);
    std::optional<NativeController> native;
    if (!a.explicit_dir.empty()) native = NativeController::load(a.explicit_dir);
    const Call dual_call = [&](const Eigen::VectorXd& th) { return dual_solve(dual, qp, th).U(0); };
    const Call ref_call = [&](const Eigen::VectorXd& th) { return solve_reference_qp(qp, th).U(0); };
    const Call explicit_call = [&](const Eigen::VectorXd& th) {
        double u0 = 0;
        native->eval(th, u0);
        return u0;
    };

    if (!a.mode.empty()) {
        const std::vector<Eigen::VectorXd> pts = read_points(a.load);
        const Call* call = a.mode == "dual"                 ? &dual_call
                           : a.mode == "reference"          ? &ref_call
                           : a.mode == "explicit" && native ? &explicit_call
                                                            : nullptr;
        if (!call) throw InputError("--mode " + a.mode + ": must be dual, reference or explicit (with --explicit DIR)");
        std::printf("%s: %ld calls, sum of u0 %.9g\n", a.mode.c_str(), a.calls, bench_calls(*call, pts, a.calls));
        return 0;
    }

    const double alpha = solve_alpha(release_problem(pb), pb.dx_max).alpha;
    const Controller online = [&](const Eigen::Vector4d& th) { return dual_call(th); };
    std::vector<Eigen::VectorXd> jog = closed_loop_points(pb, online, alpha, 1);
    for (Eigen::VectorXd& th : closed_loop_points(pb, online, alpha, -1)) jog.push_back(std::move(th));
    // The jog mostly visits states where no constraint is active; uniform points of the box
    // (where the QP is feasible) are the harder case for the online QPs.
    std::vector<Eigen::VectorXd> box;
    for (Eigen::VectorXd& th : random_points(qp.theta_box, jog.size(), 1))
        if (dual.solve(qp.f + qp.F * th, qp.b + qp.S * th).feasible) box.push_back(std::move(th));
    if (!a.save.empty()) {
        std::ofstream f(a.save);
        for (const Eigen::VectorXd& th : a.set == "box" ? box : jog)
            f << std::setprecision(17) << th.transpose() << "\n";
        return 0;
    }

    std::printf("problem         %s: p = %d, c = %d (%zu blocks), %d variables, %d rows; Ts = %g s, alpha = %.9g m/s\n",
                a.file.c_str(), pb.mpc.p, pb.mpc.c, pb.mpc.blocks.size(), qp.n_vars(), qp.n_rows(), pb.mpc.Ts, alpha);
    for (const auto& [title, pts] : {std::pair{"jog: the samples of the paper's jog forward and backward (nonlinear "
                                               "crane, dual QP in the loop)",
                                               &jog},
                                     std::pair{"box: uniform in the parameter box, where the QP is feasible", &box}}) {
        const long n = static_cast<long>(pts->size());
        std::printf("\n%s, %ld points\n", title, n);
        // The dual QP must solve the same QP: its u0 against the reference at the reference's points.
        const long nr = std::min(a.reference_calls, n);
        double agree = 0;
        for (long i = 0; i < nr; ++i) {
            const Eigen::VectorXd& th = spread(*pts, nr, i);
            agree = std::max(agree, std::abs(dual_call(th) - ref_call(th)));
        }
        long iterations = 0;
        int most = 0;
        for (const Eigen::VectorXd& th : *pts) {
            const int it = dual_solve(dual, qp, th).iterations;
            iterations += it;
            most = std::max(most, it);
        }
        std::printf(
            "dual QP         max |u0 - u0_exact| = %.3g N over %ld points; %.2f iterations per solve on average, "
            "%d at most\n",
            agree, nr, static_cast<double>(iterations) / static_cast<double>(n), most);
        struct Row {
            std::string name;
            Timing t;
        };
        std::vector<Row> rows;
        if (native) {  // timed inside the controller's sandbox process (no round trip counted)
            Timing t;
            t.calls = std::max<long>(n, static_cast<long>(a.min_time * 1e7));
            std::tie(t.mean, t.max.emplace()) = native->time_calls(*pts, t.calls);
            rows.push_back({std::string("explicit C (") + native->real() + ", host cc -O2)", t});
        }
        rows.push_back({"dual active-set QP (double)", time_calls(dual_call, *pts, n, a.min_time, true)});
        rows.push_back({"reference QP (CGAL, exact)", time_calls(ref_call, *pts, nr, 0, true)});
        std::printf("%-36s %10s %12s %12s %14s %10s\n", "per control step", "calls", "mean", "max",
                    native ? "vs explicit" : "vs dual", "mean/Ts");
        for (const Row& r : rows)
            std::printf("%-36s %10ld %12s %12s %13.3gx %9.3g%%\n", r.name.c_str(), r.t.calls,
                        duration(r.t.mean).c_str(), r.t.max ? duration(*r.t.max).c_str() : "-",
                        r.t.mean / rows.front().t.mean, 100 * r.t.mean / pb.mpc.Ts);
    }
    std::printf(
        "\nbudget          Ts = %g s; a 168 MHz Cortex-M4F has %.3g M cycles per step (the explicit controller's\n"
        "                instructions per call on M4F / M0+ are measured under QEMU: targets/README.md)\n",
        pb.mpc.Ts, 168e6 * pb.mpc.Ts / 1e6);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        return run(parse(argc, argv));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_online_vs_explicit: %s\n", e.what());
        return 2;
    }
}
