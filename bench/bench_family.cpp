// The rope-length grid of a crane with a hoist (issue 34): the online stage's choice of lengths
// and scheduling, and the scheduled rule's jog at every check length against the full MPC
// designed there. Usage: bench_family CRANE_FILE [MAX_MEMBERS]
#include "crane/crane_file.hpp"
#include "family/schedule.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>

using namespace empcc;

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: bench_family CRANE_FILE [MAX_MEMBERS]\n");
        return 1;
    }
    try {
        const CraneProblem pb = load_crane_problem(argv[1]);
        const std::size_t max_members = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 16;
        const auto t0 = std::chrono::steady_clock::now();
        const GridChoice c = choose_grid(pb, RopeTargets{}, max_members,
                                         [](const std::string& s) { std::cerr << "  grid: " << s << "\n"; });
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("grid (%s, %.1f s): %s\n", c.met ? "targets met" : "TARGETS MISSED", secs, c.why.c_str());
        for (std::size_t k = 0; k < c.grid.size(); ++k)
            std::printf("  l_%zu = %.4f m, alpha %.4f m/s\n", k, c.grid.lengths[k], c.grid.alphas[k]);
        std::printf(
            "| l [m] | overshoot / full MPC [m] | residual sway / full MPC [rad] | limits exceeded (N, m/s) | ok "
            "|\n|---|---|---|---|---|\n");
        const RopeController rule = [&] {
            std::vector<Controller> m;
            for (double l : c.grid.lengths) m.push_back(full_mpc(at_rope_length(pb, l)).controller);
            return scheduled_controller(c.grid, m);
        }();
        auto alpha = [&](double l) { return c.grid.alpha_at(l); };
        for (double l : check_lengths(c.grid, pb.hoist->l_min, pb.hoist->l_max, 20)) {
            const RopeCheck r = check_length(pb, l, rule, alpha, RopeTargets{});
            std::printf("| %.4f | %.3f / %.3f | %.5f / %.5f | %.3g, %.3g | %s |\n", l, r.overshoot, r.full_overshoot,
                        r.scheduled.residual_sway, r.full.residual_sway, r.scheduled.force_excess,
                        r.scheduled.velocity_excess, r.ok ? "yes" : r.failed.c_str());
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_family: %s\n", e.what());
        return 2;
    }
}
