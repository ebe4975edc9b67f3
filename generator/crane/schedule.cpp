#include "crane/schedule.hpp"

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "crane/alpha.hpp"
#include "crane/qp.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

namespace empcc {

RopeController reformed_mpc(const CraneProblem& model) {
    return [model](const Eigen::Vector4d& theta, double l) {
        if (!(std::isfinite(l) && l > 0))
            throw InputError("MPC re-formed at the rope length: l = " + std::to_string(l) +
                             " m; it needs the rope length measured on a hoisting plant");
        const CraneProblem at = at_rope_length(model, l);
        return online_mpc_fast(to_mpqp(build_crane_qp(at), at.domain))(theta);
    };
}

namespace {

// The bracketing root of (19) at each rope length, into `solved`; the lengths whose predicted
// overshoot peaks at the horizon's last step into `short_horizon`.
void solve_alphas(const CraneProblem& model, const std::vector<double>& lengths, int threads,
                  std::map<double, double>& solved, std::set<double>& short_horizon) {
    std::vector<double> alpha(lengths.size());
    std::vector<char> at_end(lengths.size(), 0);
    parallel(threads, lengths.size(), [&](std::size_t i) {
        const CraneProblem at = at_rope_length(model, lengths[i]);
        const ReleaseProblem rp = release_problem(at);
        alpha[i] = alpha_by_bracketing(rp, at.dx_max).alpha;
        at_end[i] = predicted_overshoot(rp, alpha[i]).peak_step == static_cast<int>(rp.F0.rows());
    });
    for (std::size_t i = 0; i < lengths.size(); ++i) {
        solved[lengths[i]] = alpha[i];
        if (at_end[i]) short_horizon.insert(lengths[i]);
    }
}

AlphaSchedule schedule_of(const std::vector<double>& grid, const std::map<double, double>& solved) {
    std::vector<double> alpha;
    for (double l : grid) alpha.push_back(solved.at(l));
    return AlphaSchedule(grid, alpha);
}

}  // namespace

AlphaSchedule alpha_schedule(const CraneProblem& model, const AlphaGrid& g, int threads) {
    if (g.points < 2 || !(g.l_max > g.l_min) || !(g.tol > 0)) throw std::invalid_argument("alpha_schedule: bad grid");
    std::vector<double> grid;
    for (int i = 0; i < g.points; ++i) grid.push_back(g.l_min + (g.l_max - g.l_min) * i / (g.points - 1));
    std::map<double, double> solved;
    std::set<double> short_horizon;
    solve_alphas(model, grid, threads, solved, short_horizon);
    const double min_width = 1e-6 * (g.l_max - g.l_min);
    for (;;) {
        std::vector<double> mids, fresh;
        for (std::size_t i = 0; i + 1 < grid.size(); ++i) mids.push_back((grid[i] + grid[i + 1]) / 2);
        for (double m : mids)
            if (!solved.count(m)) fresh.push_back(m);
        solve_alphas(model, fresh, threads, solved, short_horizon);
        const AlphaSchedule s = schedule_of(grid, solved);
        std::vector<double> refine;
        for (std::size_t i = 0; i < mids.size(); ++i)
            if (std::abs(s.at(mids[i]) - solved.at(mids[i])) > g.tol && grid[i + 1] - grid[i] > min_width)
                refine.push_back(mids[i]);
        if (refine.empty()) break;
        grid.insert(grid.end(), refine.begin(), refine.end());
        std::sort(grid.begin(), grid.end());
    }
    AlphaSchedule s = schedule_of(grid, solved);
    for (double l : grid)
        if (short_horizon.count(l)) s.short_horizon.push_back(l);
    return s;
}

}  // namespace empcc
