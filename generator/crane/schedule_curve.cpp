// alpha(l) as the schedule evaluates it, apart from the solves that make its knots
// (schedule.cpp): no exceptions, so that the browser console's ZV ghost (targets/wasm) runs this
// very interpolant.
#include "crane/schedule.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace empcc {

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
        raise_logic("AlphaSchedule: at least two increasing rope lengths, one alpha each");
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

}  // namespace empcc
