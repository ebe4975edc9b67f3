// The engine's first try at each LP: a dual simplex whose basis is d of the constraints
// (rows and variable bounds), so every step is a d x d solve and one pass over the rows. The
// engine's LPs have d <= 9 variables and a few hundred rows; GLPK's simplex works on the
// m x m basis of the rows' slacks and spent ten times as long on them. With every variable
// bounded, the box's best corner is a dual feasible start, so there is no phase one. The
// answer is not trusted here: lp_glpk.cpp validates it by duality as any other, and gives way
// to GLPK when this returns false (degenerate cycling, a near-singular basis, infeasibility).
#include "numerics/lp.hpp"

#include <cmath>
#include <limits>

namespace empcc::lp {

namespace {

constexpr int max_dim = 16;
using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_dim, max_dim>;  // no heap
using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, max_dim, 1>;

// Constraint q of the LP: rows first (position in `rows`), then x_j <= hi_j, then -x_j <= -lo_j.
struct Constraints {
    const Eigen::MatrixXd& G;
    const Eigen::VectorXd& w;
    const std::vector<int>& rows;
    const Bounds& bounds;
    int m, d;
    void normal(int q, SmallVec& a) const {
        if (q < m) {
            a = G.row(rows[static_cast<std::size_t>(q)]).transpose();
            return;
        }
        a.setZero(d);
        a(q < m + d ? q - m : q - m - d) = q < m + d ? 1 : -1;
    }
    double rhs(int q) const {
        if (q < m) return w(rows[static_cast<std::size_t>(q)]);
        return q < m + d ? bounds.hi(q - m) : -bounds.lo(q - m - d);
    }
    double violation(int q, const SmallVec& x) const {
        if (q < m) return G.row(rows[static_cast<std::size_t>(q)]).dot(x) - w(rows[static_cast<std::size_t>(q)]);
        return q < m + d ? x(q - m) - bounds.hi(q - m) : bounds.lo(q - m - d) - x(q - m - d);
    }
};

// Most violated constraint at x beyond tol (relative to 1 + |rhs|), or -1.
int most_violated(const Constraints& C, const SmallVec& x, double tol) {
    int q = -1;
    double worst = 0;
    for (int i = 0; i < C.m + 2 * C.d; ++i) {
        const double v = C.violation(i, x) / (1 + std::abs(C.rhs(i)));
        if (v > tol && v > worst) {
            worst = v;
            q = i;
        }
    }
    return q;
}

}  // namespace

bool dense_optimum(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                   const Eigen::VectorXd& c, const Bounds& bounds, Eigen::VectorXd& x_out, Eigen::VectorXd& y,
                   Basis& basis) {
    const int d = static_cast<int>(G.cols()), m = static_cast<int>(rows.size());
    if (d == 0 || d > max_dim || !bounds.lo.allFinite() || !bounds.hi.allFinite()) return false;
    const Constraints C{G, w, rows, bounds, m, d};
    // Start: each variable at the bound its objective coefficient points to (duals |c_j|).
    std::vector<int> B(static_cast<std::size_t>(d));
    for (int j = 0; j < d; ++j) B[j] = c(j) >= 0 ? m + j : m + d + j;
    Small AB(d, d);
    SmallVec bB(d), x(d), u(d), v(d), a(d);
    const int max_steps = 8 * (m + 2 * d) + 50;  // far above the tens these LPs take: cycling
    for (int step = 0;; ++step) {
        if (step > max_steps) return false;
        for (int k = 0; k < d; ++k) {
            C.normal(B[k], a);
            AB.row(k) = a.transpose();
            bB(k) = C.rhs(B[k]);
        }
        const Eigen::PartialPivLU<Small> lu(AB);
        if (!(lu.rcond() > 1e-12)) return false;
        x = lu.solve(bB);
        u = lu.transpose().solve(SmallVec(c));  // c = AB' u, u >= 0 (dual feasible)
        const int q = most_violated(C, x, 1e-12);
        if (q < 0) break;
        // q enters; the basic constraint whose dual reaches zero first leaves: a_q = AB' v.
        C.normal(q, a);
        v = lu.transpose().solve(a);
        const double vmax = v.cwiseAbs().maxCoeff();
        int leave = -1;
        double t_min = std::numeric_limits<double>::infinity();
        for (int k = 0; k < d; ++k)
            if (v(k) > 1e-11 * vmax) {
                const double t = std::max(0.0, u(k)) / v(k);
                if (t < t_min || (t == t_min && B[k] < B[leave])) {  // ties: smallest index (Bland)
                    t_min = t;
                    leave = k;
                }
            }
        if (leave < 0) return false;  // the dual is unbounded: infeasible, for GLPK to confirm
        B[leave] = q;
    }
    x_out = x;
    y.setZero(m);
    basis = Basis{};
    for (int k = 0; k < d; ++k) {
        if (B[k] < m) {
            y(B[k]) = std::max(0.0, u(k));
            basis.rows.push_back(B[k]);
        } else if (B[k] < m + d) {
            basis.at_upper.push_back(B[k] - m);
        } else {
            basis.at_lower.push_back(B[k] - m - d);
        }
    }
    return true;
}

}  // namespace empcc::lp
