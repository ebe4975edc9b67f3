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

// Fritsch-Carlson slopes of the data (x, y): the three-point slopes, set to 0 at a local extremum
// and limited so that the cubic on each interval keeps the data's monotonicity.
std::vector<double> hermite_slopes(const std::vector<double>& x, const std::vector<double>& y) {
    const std::size_t n = x.size();
    std::vector<double> d(n - 1), m(n);
    for (std::size_t i = 0; i + 1 < n; ++i) d[i] = (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
    m[0] = d[0];
    m[n - 1] = d[n - 2];
    for (std::size_t i = 1; i + 1 < n; ++i) m[i] = d[i - 1] * d[i] <= 0 ? 0 : (d[i - 1] + d[i]) / 2;
    for (std::size_t i = 0; i + 1 < n; ++i) {
        if (d[i] == 0) {
            m[i] = m[i + 1] = 0;
            continue;
        }
        const double a = m[i] / d[i], b = m[i + 1] / d[i], r = std::hypot(a, b);
        if (r > 3) m[i] = 3 * a / r * d[i], m[i + 1] = 3 * b / r * d[i];
    }
    return m;
}

}  // namespace

AlphaSchedule::AlphaSchedule(std::vector<double> grid, std::vector<double> values)
    : l(std::move(grid)), alpha(std::move(values)) {
    if (l.size() < 2 || alpha.size() != l.size() || !std::is_sorted(l.begin(), l.end()) ||
        std::adjacent_find(l.begin(), l.end()) != l.end())
        throw std::invalid_argument("AlphaSchedule: at least two increasing rope lengths, one alpha each");
    slope = hermite_slopes(l, alpha);
}

double AlphaSchedule::at(double x) const {
    if (!(x > l.front())) return alpha.front();
    if (!(x < l.back())) return alpha.back();
    const std::size_t i = static_cast<std::size_t>(std::upper_bound(l.begin(), l.end(), x) - l.begin()) - 1;
    const double h = l[i + 1] - l[i], t = (x - l[i]) / h, t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * alpha[i] + (t3 - 2 * t2 + t) * h * slope[i] + (-2 * t3 + 3 * t2) * alpha[i + 1] +
           (t3 - t2) * h * slope[i + 1];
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
