// Explicit-sized by design: for each crane and a budget of 32, 8 and 128 KiB of flash (tables
// and Cortex-M4F code), `generate --flash-budget` from an empty cache, timed, with the chosen
// controller's fit to the full MPC (FitPolicy, explore/fidelity.hpp: every run's sway while
// pressed at most 1.25 x the full MPC's + 0.25 deg, overshoot within 7.5 % of dx_max, limits
// within 0.5 % beyond the full MPC's own excess), the bound that decides and the worst run of
// the sway and the overshoot; target: explore + generate under 10 min on 2 cores.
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
            std::printf("%-22s %7zu  none: %s (%.1f s)\n", std::filesystem::path(row.file).filename().c_str(),
                        row.budget, no_fit_message(lp, b.exploration).c_str(), s);
            std::fflush(stdout);
            return;
        }
        const CandidateResult& c = b.chosen();
        const std::vector<FitBound> fit = candidate_bounds(b.exploration, c);
        const FitBound& over = fit[0];
        const FitBound& sway = fit[1];
        std::printf("%-22s %7zu  %-18s %6zu (%6zu)  %-4s  %-36s  %.4f of %.4f (%s)  %.4f of %.4f (%s)  %6.1f s%s\n",
                    std::filesystem::path(row.file).filename().c_str(), row.budget, c.candidate.name.c_str(), c.flash,
                    c.tables, b.exploration.chosen_fits ? "kept" : "NOT", deciding_bound(fit).name.c_str(), over.value,
                    over.bound, over.run.c_str(), sway.value, sway.bound, sway.run.c_str(), s,
                    s < 600 ? "" : " MISS (> 600 s)");
    } catch (const std::exception& e) {
        std::printf("%-22s %7zu  none: %s\n", std::filesystem::path(row.file).filename().c_str(), row.budget, e.what());
    }
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    double time_limit = 60;
    int threads = 2;
    std::vector<std::string> files;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--time-limit") && i + 1 < argc)
            time_limit = std::atof(argv[++i]);
        else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc)
            threads = std::atoi(argv[++i]);
        else
            files.push_back(argv[i]);
    }
    if (files.empty())
        for (const char* f : {"examples/paper_crane.json", "tests/data/workshop_crane.json", "tests/data/lab_rig.json",
                              "tests/data/long_rope_crane.json", "tests/data/harbour_crane.json"})
            files.push_back(std::string(EMPCC_SOURCE_DIR) + "/" + f);
    std::printf("%-22s %7s  %-18s %15s  %-4s  %-36s  %-28s  %-28s  %s\n", "crane", "budget", "chosen", "flash (tables)",
                "fit", "deciding bound", "overshoot gap [m] (run)", "sway pressed [rad] (run)", "explore + generate");
    const std::string cache =
        (std::filesystem::temp_directory_path() / ("bench_explore_" + std::to_string(::getpid()))).string();
    for (const std::string& f : files)
        for (std::size_t budget : {32 * 1024, 8 * 1024, 128 * 1024}) {
            std::filesystem::remove_all(cache);
            run({f, budget}, cache, time_limit, threads);
        }
    std::filesystem::remove_all(cache);
}
