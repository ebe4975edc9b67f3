// The reference-handling dimension of issue 17, measured: the operator only ever sends
// w1 in {0, +alpha, -alpha}, so instead of one controller over the 4-D box (w1 continuous,
// dx_max changeable at run time) the firmware could hold one 3-D controller per value.
// For each crane file this prints the float-table flash of the 4-D controller against the
// three w1 slices (their mpQP: f = F_w1 w1, b = b + S_w1 w1, theta = the three states),
// and against the two a mirror would need when the problem is odd (issue 18).
// bench/data/paper_b5f_v5_env.json is the paper crane's formulation that generate chose for
// 32 KiB before the reference knob existed (blocks 3, 7, 10, 13, 17, velocity steps 1-5, the
// envelope box).
//   cmake --build build --target bench_reference_slices && build/bench_reference_slices FILE...
#include "core/error.hpp"
#include "crane/alpha.hpp"
#include "pipeline/pipeline.hpp"

#include <cstdio>
#include <exception>
#include <filesystem>

using namespace empcc;

namespace {

// The mpQP of problem with w1 (its last parameter) fixed at w.
LoadedProblem w1_slice(const LoadedProblem& problem, double w) {
    const MpQP& q = problem.mpqp;
    const Eigen::Index d = q.F.cols() - 1;
    LoadedProblem s;
    s.path = problem.path;
    s.kind = ProblemKind::MpQP;
    s.mpqp = q;
    s.mpqp.f = q.f + q.F.col(d) * w;
    s.mpqp.F = q.F.leftCols(d);
    s.mpqp.b = q.b + q.S.col(d) * w;
    s.mpqp.S = q.S.leftCols(d);
    s.mpqp.theta_box.lo = q.theta_box.lo.head(d);
    s.mpqp.theta_box.hi = q.theta_box.hi.head(d);
    s.mpqp.theta_box.names.resize(static_cast<std::size_t>(d));
    return s;
}

std::size_t flash(const LoadedProblem& problem, double time_limit) {
    GenerateOptions go;
    go.partition.time_limit = time_limit;
    const GenerateResult r = generate_controller(problem, go);
    std::printf("    %-28s %7zu regions %6zu laws %8zu B\n", problem.is_crane() ? "continuous w1 (4-D)" : "slice",
                r.partition.regions.size(), r.merged.laws.size(), r.bytes.total());
    std::fflush(stdout);
    return r.bytes.total();
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s CRANE_FILE...\n", argv[0]);
        return 1;
    }
    const double time_limit = 300;
    for (int i = 1; i < argc; ++i) {
        std::printf("%s\n", std::filesystem::path(argv[i]).filename().c_str());
        try {
            const LoadedProblem file = load_problem(argv[i]);
            if (!file.is_crane()) throw InputError(std::string(argv[i]) + ": not a crane file");
            CraneProblem pb = file.crane;
            pb.mpc.reference = ReferenceHandling::Continuous;  // the 4-D controller, whatever the file says
            const LoadedProblem lp = crane_problem(argv[i], pb);
            const double alpha = solve_alpha(release_problem(lp.crane), lp.crane.dx_max).alpha;
            const std::size_t full = flash(lp, time_limit);
            const std::size_t zero = flash(w1_slice(lp, 0), time_limit);
            const std::size_t plus = flash(w1_slice(lp, alpha), time_limit);
            const std::size_t minus = flash(w1_slice(lp, -alpha), time_limit);
            std::printf("  w1 in {0, +-%.4f}: three slices %zu B (%.2f x the 4-D), with a mirror %zu B (%.2f x)\n\n",
                        alpha, zero + plus + minus, double(zero + plus + minus) / double(full), zero + plus,
                        double(zero + plus) / double(full));
        } catch (const std::exception& e) {
            std::printf("  stopped: %s\n\n", e.what());
        }
        std::fflush(stdout);
    }
    return 0;
}
