// Explicit-solution benchmark (issue 4): for the paper crane (p = 100, default box) with
// several control horizons, move blocking and reduced cart-velocity rows, prints regions,
// distinct first-move laws, wall time, regions/s, peak memory and the certificate, beside the
// exploration time of the engine before issue 20 (all-50-digit KKT rows, GLPK for every LP;
// measured on this 2-core machine: c = 3, 5, 5 held and blocked at b51b1b6, the others as the
// issue reports them) and the targets. --sets DIR
// writes each partition's active sets (DIR/<name>.sets, one region per line, sorted): the
// files tests/data/partition_sets/ compares new engines against.
// --explore-only skips the certificate.
//   cmake --build build --target bench_mpqp && build/bench_mpqp [--only NAME] [--threads N] [--time-limit S] [--sets DIR] [--explore-only]
#include "engine/sampled_check.hpp"
#include "reference/reference_qp.hpp"
#include "engine/mpqp.hpp"
#include "crane/qp.hpp"

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

using namespace empcc;

namespace {

struct Config {
    std::string name;
    int c;
    std::vector<int> blocks;  // empty: c blocks of 1
    int velocity_steps;  // first k steps carry the cart-velocity rows
    Tail tail;
    const char* before;  // the 50-digit engine's exploration (2 threads), for the comparison
    const char* target;  // issue 20's target for the exploration
};

double peak_rss_mb() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace

int main(int argc, char** argv) {
    std::string only, sets;
    int threads = 2;
    bool explore_only = false;
    double time_limit = 1800;  // the budget for the paper configuration
    for (int i = 1; i < argc; ++i) {
        const bool value = i + 1 < argc;
        if (!std::strcmp(argv[i], "--explore-only"))
            explore_only = true;
        else if (value && !std::strcmp(argv[i], "--time-limit"))
            time_limit = std::atof(argv[++i]);
        else if (value && !std::strcmp(argv[i], "--only"))
            only = argv[++i];
        else if (value && !std::strcmp(argv[i], "--threads"))
            threads = std::atoi(argv[++i]);
        else if (value && !std::strcmp(argv[i], "--sets"))
            sets = argv[++i];
        else {
            std::fprintf(stderr, "bench_mpqp: unknown option or missing value: %s\n", argv[i]);
            return 2;
        }
    }
    const Tail Z = Tail::Zero;
    const std::vector<Config> configs = {
        {"c=3", 3, {}, 100, Z, "9.1", ""},
        {"c=5", 5, {}, 100, Z, "46.1", "< 6"},
        {"c=5/hold", 5, {}, 100, Tail::Hold, "22.5", ""},
        {"blocked", 50, std::vector<int>(5, 10), 10, Z, "0.2", ""},  // examples/paper_crane_blocked.json
        {"c=10", 10, {}, 100, Z, "449.5", "< 45"},
        {"c=20", 20, {}, 100, Z, "", ""},
        {"c=50", 50, {}, 100, Z, "stopped 3739", "< 1800"},
        {"c=50/5blocks", 50, std::vector<int>(5, 10), 100, Z, "556", "< 60"},
        {"c=50/10blocks", 50, std::vector<int>(10, 5), 100, Z, "", ""},
        {"c=5/vel10", 5, {}, 10, Z, "", ""},
    };
    std::printf("%-14s %9s %8s %9s %12s %7s %9s %8s %9s %9s  %s\n", "config", "regions", "u0 laws", "explore s",
                "before s", "target", "regions/s", "RSS MB", "min rad", "cert s", "certificate");
    for (const Config& cfg : configs) {
        if (!only.empty() && cfg.name != only) continue;
        CraneProblem pb = load_crane_problem(EMPCC_SOURCE_DIR "/examples/paper_crane.json");
        pb.mpc.c = cfg.c;
        pb.mpc.tail = cfg.tail;
        pb.mpc.blocks = cfg.blocks.empty() ? std::vector<int>(static_cast<std::size_t>(cfg.c), 1) : cfg.blocks;
        pb.mpc.velocity_steps.clear();
        for (int k = 1; k <= cfg.velocity_steps; ++k) pb.mpc.velocity_steps.push_back(k);
        const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
        MpqpOptions opt;
        opt.threads = threads;
        opt.time_limit = time_limit;
        const auto t0 = std::chrono::steady_clock::now();
        CertifiedPartition cp;
        if (explore_only)
            cp.partition = solve_mpqp(qp, reference_oracle(), opt);
        else
            cp = solve_certified(qp, reference_oracle(), opt);
        const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const Partition& part = cp.partition;
        const PartitionSummary s = summarize(part);
        const CoverageCertificate& c = cp.certificate;
        char verdict[200];
        if (part.frontier > 0)
            std::snprintf(verdict, sizeof verdict, "STOPPED at the time limit, %zu tasks left", part.frontier);
        else if (explore_only)
            std::snprintf(verdict, sizeof verdict, "not certified (--explore-only)");
        else
            std::snprintf(verdict, sizeof verdict,
                          "%s: %zu facets, %zu uncovered (%zu missing), %zu overlaps (%zu same-optimiser), %d repairs",
                          c.passed() ? "passed" : "FAILED", c.facets, c.uncovered, c.missing, c.overlapping_facets,
                          c.same_optimiser_overlaps, cp.repairs);
        std::printf("%-14s %9zu %8zu %9.1f %12s %7s %9.0f %8.0f %9.2g %9.1f  %s\n", cfg.name.c_str(), s.regions,
                    s.first_move_laws, part.seconds, cfg.before, cfg.target,
                    static_cast<double>(s.regions) / part.seconds, peak_rss_mb(), s.min_radius, total - part.seconds,
                    verdict);
        std::fflush(stdout);
        if (!sets.empty()) {
            std::string file = cfg.name;
            for (char& ch : file)
                if (ch == '/' || ch == '=') ch = '_';
            std::ofstream out(sets + "/" + file + ".sets");
            for (const CriticalRegion& r : part.regions) {  // sorted by active set
                for (std::size_t i = 0; i < r.active.size(); ++i) out << (i ? " " : "") << r.active[i];
                out << '\n';
            }
        }
    }
}
