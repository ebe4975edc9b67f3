// Explicit-sized by design (issue 17): for each crane and a budget of 32, 8 and 128 KiB,
// `generate --flash-budget` from an empty cache, timed, and the chosen controller's figures
// against the targets:
//   the paper jog's overshoot within 0.01 m of the full MPC's on the nominal plant and on the
//   one with parameter errors, residual sway at most the full MPC's + 0.002 rad, no limit
//   exceeded beyond the full MPC's own excess on the same run, explore + generate under 10 min
//   on 2 cores.
//   cmake --build build --target bench_explore && build/bench_explore [--time-limit S] [--threads N] [FILE...]
#include "explore/budget.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <unistd.h>
#include <filesystem>
#include <string>
#include <vector>

using namespace empcc;

namespace {

struct Row {
    std::string file;
    std::size_t budget;
};

void run(const Row& row, const std::string& cache, double time_limit, int threads) {
    ExploreOptions eo;
    eo.threads = threads;
    eo.flash_budget = row.budget;
    eo.solve_time_limit = time_limit;
    eo.cache_dir = cache;
    GenerateOptions go;
    go.partition.threads = threads;
    const auto t0 = std::chrono::steady_clock::now();
    const LoadedProblem lp = load_problem(row.file);
    try {
        const BudgetedController b = generate_within_budget(lp, eo, go);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!b.fits()) {
            std::printf("%-28s %7zu  none: %s (%.1f s)\n", std::filesystem::path(row.file).filename().c_str(), row.budget,
                        no_fit_message(lp, b.exploration).c_str(), s);
            std::fflush(stdout);
            return;
        }
        const CandidateResult& c = b.chosen();
        const Fidelity& f = c.fidelity;
        const double sway_limit = b.exploration.reference.residual_sway + 0.002;
        const bool gaps = f.jog_gap_nominal <= 0.01 && f.jog_gap_errors <= 0.01;
        const bool sway = f.residual_sway <= sway_limit;
        const bool limits = f.force_excess_gap <= 1e-9 && f.velocity_excess_gap <= 1e-9;
        std::printf("%-28s %7zu  %-14s %7zu  %7.4f %7.4f %s  %7.4f (<= %.4f) %s  %9.2g %s  %7.1f s%s %s\n",
                    std::filesystem::path(row.file).filename().c_str(), row.budget, c.candidate.name.c_str(), c.flash,
                    f.jog_gap_nominal, f.jog_gap_errors, gaps ? "met " : "MISS", f.residual_sway, sway_limit,
                    sway ? "met " : "MISS", std::max(f.force_excess_gap, f.velocity_excess_gap), limits ? "met " : "MISS", s,
                    "", s < 600 ? "" : "MISS (> 600 s)");
    } catch (const std::exception& e) {
        std::printf("%-28s %7zu  none: %s\n", std::filesystem::path(row.file).filename().c_str(), row.budget, e.what());
    }
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    double time_limit = 60;
    int threads = 2;
    std::vector<std::string> files;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--time-limit") && i + 1 < argc) time_limit = std::atof(argv[++i]);
        else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::atoi(argv[++i]);
        else files.push_back(argv[i]);
    }
    if (files.empty())
        for (const char* f : {"examples/paper_crane.json", "tests/data/workshop_crane.json", "tests/data/lab_rig.json",
                              "tests/data/long_rope_crane.json"})
            files.push_back(std::string(EMPCC_SOURCE_DIR) + "/" + f);
    std::printf("%-28s %7s  %-14s %7s  %-20s  %-24s  %-14s  %s\n", "crane", "budget", "chosen", "flash",
                "jog gap nom / err [m]", "residual sway [rad]", "excess over full", "explore + generate");
    const std::string cache = (std::filesystem::temp_directory_path() / ("bench_explore_" + std::to_string(::getpid()))).string();
    for (const std::string& f : files)
        for (std::size_t budget : {32 * 1024, 8 * 1024, 128 * 1024}) {
            std::filesystem::remove_all(cache);
            run({f, budget}, cache, time_limit, threads);
        }
    std::filesystem::remove_all(cache);
}
