#include "redundancy.hpp"

#include <algorithm>
#include <limits>

namespace empcc::bench {

namespace {

enum State : char { Undecided, Facet, Redundant };

// Two unit rows describing the same hyperplane (up to rounding).
bool twins(const Region& reg, int k, int l, bool exact) {
    if (exact) return reg.A.row(k) == reg.A.row(l) && reg.b(k) == reg.b(l);
    return (reg.A.row(k) - reg.A.row(l)).cwiseAbs().maxCoeff() <= 1e-12 && std::abs(reg.b(k) - reg.b(l)) <= 1e-12;
}

// Rows first crossed by the ray x0 -> x* among the undecided ones (all of them when the
// first hit is not unique). Floating version: ties within kTieTol of the hit point.
constexpr double kTieTol = 1e-12;

std::vector<int> first_hit_double(const Region& reg, const std::vector<char>& state, const Eigen::VectorXd& x0,
                                  const Eigen::VectorXd& xs) {
    const Eigen::VectorXd dir = xs - x0;
    double tmin = std::numeric_limits<double>::infinity();
    int kmin = -1;
    for (int k = 0; k < reg.A.rows(); ++k) {
        if (state[k] != Undecided) continue;
        const double den = reg.A.row(k).dot(dir);
        if (den <= 0) continue;
        const double t = (reg.b(k) - reg.A.row(k).dot(x0)) / den;
        if (t < tmin) tmin = t, kmin = k;
    }
    if (kmin < 0) return {};
    const Eigen::VectorXd p = x0 + tmin * dir;
    std::vector<int> hit{kmin};
    for (int k = 0; k < reg.A.rows(); ++k)
        if (k != kmin && state[k] == Undecided && reg.A.row(k).dot(dir) > 0 &&
            reg.A.row(k).dot(p) - reg.b(k) >= -kTieTol)
            hit.push_back(k);
    return hit;
}

std::vector<int> first_hit_exact(const Region& reg, const std::vector<char>& state, const Eigen::VectorXd& x0,
                                 const std::vector<mpq_class>& xs) {
    const int d = static_cast<int>(reg.A.cols());
    std::vector<mpq_class> q0(static_cast<size_t>(d)), dir(static_cast<size_t>(d));
    for (int j = 0; j < d; ++j) {
        q0[j] = x0(j);
        dir[j] = xs[j] - q0[j];
    }
    std::vector<int> hit;
    mpq_class best_num, best_den, num, den, lhs, rhs;
    for (int k = 0; k < reg.A.rows(); ++k) {
        if (state[k] != Undecided) continue;
        den = 0;
        num = reg.b(k);
        for (int j = 0; j < d; ++j) {
            const mpq_class a(reg.A(k, j));
            den += a * dir[j];
            num -= a * q0[j];
        }
        if (sgn(den) <= 0) continue;
        if (hit.empty()) {
            hit = {k};
            best_num = num, best_den = den;
            continue;
        }
        lhs = num * best_den;  // t_k vs t_best, both denominators positive
        rhs = best_num * den;
        const int c = cmp(lhs, rhs);
        if (c < 0) {
            hit = {k};
            best_num = num, best_den = den;
        } else if (c == 0) {
            hit.push_back(k);
        }
    }
    return hit;
}

bool strictly_interior(const Region& reg, const Eigen::VectorXd& x0, bool exact) {
    for (int k = 0; k < reg.A.rows(); ++k) {
        if (exact) {
            mpq_class s = reg.b(k);
            for (int j = 0; j < reg.A.cols(); ++j) s -= mpq_class(reg.A(k, j)) * mpq_class(x0(j));
            if (sgn(s) <= 0) return false;
        } else if (reg.b(k) - reg.A.row(k).dot(x0) <= 0) {
            return false;
        }
    }
    return true;
}

}  // namespace

Chebyshev chebyshev(LpSolver& lp, const Region& reg) {
    const int d = static_cast<int>(reg.A.cols());
    Eigen::MatrixXd Ac(reg.A.rows(), d + 1);
    Ac << reg.A, Eigen::VectorXd::Ones(reg.A.rows());
    lp.load(Ac, reg.b);
    Eigen::VectorXd start(d + 1);  // the point the region was built from, with its least slack
    start << reg.theta, (reg.b - reg.A * reg.theta).minCoeff();
    lp.set_start(start);
    Eigen::VectorXd c = Eigen::VectorXd::Zero(d + 1);
    c(d) = 1;
    const LpAnswer a = lp.maximize(c, 0.0);
    Chebyshev ch;
    ch.ok = a.status == LpAnswer::Optimal;
    if (!ch.ok) return ch;
    ch.positive = a.above;
    ch.radius = a.value;
    ch.centre = a.x.head(d);
    return ch;
}

FacetResult facets_classic(LpSolver& lp, const Region& reg) {
    const long start = lp.lps;
    FacetResult res;
    lp.load(reg.A, reg.b);
    lp.set_start(reg.theta);
    for (int j = 0; j < reg.A.rows(); ++j) {
        lp.set_row(j, true, reg.b(j) + 1);
        const LpAnswer a = lp.maximize(reg.A.row(j).transpose(), reg.b(j));
        if (a.status != LpAnswer::Optimal) res.ok = false;
        if (std::abs(a.value - reg.b(j)) < 1e-6) ++res.near;
        const bool facet = a.status == LpAnswer::Optimal && a.above;
        lp.set_row(j, facet, reg.b(j));
        if (facet) res.facets.push_back(j);
    }
    res.lps = lp.lps - start;
    return res;
}

FacetResult facets_clarkson(LpSolver& lp, const Region& reg, const Eigen::VectorXd& x0, bool screen) {
    const long start = lp.lps;
    const int m = static_cast<int>(reg.A.rows());
    const bool exact = lp.exact();
    FacetResult res;
    if (!strictly_interior(reg, x0, exact)) {
        res.ok = false;
        return res;
    }
    lp.load(reg.A, reg.b);
    lp.set_start(x0);
    std::vector<char> state(static_cast<size_t>(m), Undecided);
    if (screen) {
        const int d = static_cast<int>(reg.A.cols());
        Eigen::VectorXd lo(d), hi(d);
        for (int k = 0; k < d; ++k) {
            const Eigen::VectorXd e = Eigen::VectorXd::Unit(d, k);
            const LpAnswer up = lp.maximize(e, 0.0), down = lp.maximize(-e, 0.0);
            if (up.status != LpAnswer::Optimal || down.status != LpAnswer::Optimal) {
                res.ok = false;
                return res;
            }
            hi(k) = up.value + 1e-9;
            lo(k) = -down.value - 1e-9;
        }
        for (int i = 0; i < m; ++i) {
            double top = 0;
            for (int k = 0; k < d; ++k) top += std::max(reg.A(i, k) * lo(k), reg.A(i, k) * hi(k));
            if (top < reg.b(i) - 1e-9) state[i] = Redundant, ++res.screened;
        }
    }
    for (int i = 0; i < m; ++i) lp.set_row(i, false, reg.b(i));

    // Decides row k by one LP against every row not known to be redundant (tie fallback).
    auto decide_fully = [&](int k) {
        for (int i = 0; i < m; ++i)
            if (i != k && state[i] == Undecided) lp.set_row(i, true, reg.b(i));
        lp.set_row(k, true, reg.b(k) + 1);
        const LpAnswer a = lp.maximize(reg.A.row(k).transpose(), reg.b(k));
        if (a.status != LpAnswer::Optimal) res.ok = false;
        state[k] = a.status == LpAnswer::Optimal && a.above ? Facet : Redundant;
        for (int i = 0; i < m; ++i) lp.set_row(i, state[i] == Facet, reg.b(i));
    };

    for (int j = 0; j < m; ++j) {
        while (state[j] == Undecided) {
            lp.set_row(j, true, reg.b(j) + 1);
            const LpAnswer a = lp.maximize(reg.A.row(j).transpose(), reg.b(j));
            lp.set_row(j, false, reg.b(j));
            if (a.status == LpAnswer::Optimal && std::abs(a.value - reg.b(j)) < 1e-6) ++res.near;
            if (a.status != LpAnswer::Optimal) {
                res.ok = false;
                state[j] = Redundant;
                break;
            }
            if (!a.above) {
                state[j] = Redundant;
                break;
            }
            std::vector<int> hit =
                exact ? first_hit_exact(reg, state, x0, lp.last_point_exact()) : first_hit_double(reg, state, x0, a.x);
            if (hit.empty()) {  // cannot happen with a valid x0 and x*: x* lies outside
                res.ok = false;
                state[j] = Redundant;
                break;
            }
            const bool same_plane =
                std::all_of(hit.begin(), hit.end(), [&](int k) { return twins(reg, hit[0], k, exact); });
            if (hit.size() == 1 || same_plane) {
                const int k = *std::min_element(hit.begin(), hit.end());
                state[k] = Facet;
                lp.set_row(k, true, reg.b(k));
            } else {  // the ray hit a lower-dimensional face: settle the rows it touches one by one
                ++res.ties;
                for (int k : hit)
                    if (state[k] == Undecided) decide_fully(k);
            }
        }
    }
    for (int i = 0; i < m; ++i)
        if (state[i] == Facet) res.facets.push_back(i);
    res.lps = lp.lps - start;
    return res;
}

}  // namespace empcc::bench
