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
#include <vector>

namespace empcc::lp {

namespace {

constexpr int max_dim = 16;
using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, max_dim, max_dim>;  // no heap
using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, max_dim, 1>;

// Constraint q of the LP: rows first (position in `rows`), then x_j <= hi_j, then -x_j <= -lo_j;
// each also stored divided by 1 + |rhs| (row-major, contiguous), for the violation scan.
struct Constraints {
    int m, d;
    std::vector<double> a, b;  // (m + 2d) x d scaled normals, scaled right-hand sides
    std::vector<double> scale;  // 1 + |rhs|

    Constraints(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows, const Bounds& bounds)
        : m(static_cast<int>(rows.size())), d(static_cast<int>(G.cols())) {
        const int n = m + 2 * d;
        a.assign(static_cast<std::size_t>(n) * d, 0.0);
        b.resize(static_cast<std::size_t>(n));
        scale.resize(static_cast<std::size_t>(n));
        for (int q = 0; q < n; ++q) {
            const double rhs = q < m ? w(rows[q]) : q < m + d ? bounds.hi(q - m) : -bounds.lo(q - m - d);
            const double s = 1 + std::abs(rhs);
            double* row = &a[static_cast<std::size_t>(q) * d];
            if (q < m)
                for (int j = 0; j < d; ++j) row[j] = G(rows[q], j) / s;
            else
                row[q < m + d ? q - m : q - m - d] = (q < m + d ? 1 : -1) / s;
            b[q] = rhs / s;
            scale[q] = s;
        }
    }
    void normal(int q, SmallVec& out) const {
        out.resize(d);
        for (int j = 0; j < d; ++j) out(j) = a[static_cast<std::size_t>(q) * d + j] * scale[q];
    }
    double rhs(int q) const { return b[q] * scale[q]; }

    // Most violated constraint at x beyond tol (relative to 1 + |rhs|), or -1.
    int most_violated(const SmallVec& x, double tol) const {
        int worst_q = -1;
        double worst = tol;
        const int n = m + 2 * d;
        for (int q = 0; q < n; ++q) {
            const double* row = &a[static_cast<std::size_t>(q) * d];
            double v = -b[q];
            for (int j = 0; j < d; ++j) v += row[j] * x(j);
            if (v > worst) {
                worst = v;
                worst_q = q;
            }
        }
        return worst_q;
    }
};

// The basis is usable when LU's pivots stay within 1e-12 of the largest (the answer is
// validated afterwards, so a cheap test of near-singularity suffices).
bool regular(const Eigen::PartialPivLU<Small>& lu) {
    const SmallVec piv = lu.matrixLU().diagonal().cwiseAbs();
    return piv.minCoeff() > 1e-12 * piv.maxCoeff();
}

}  // namespace

bool dense_optimum(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                   const Eigen::VectorXd& c, const Bounds& bounds, Eigen::VectorXd& x_out, Eigen::VectorXd& y,
                   Basis& basis) {
    const int d = static_cast<int>(G.cols()), m = static_cast<int>(rows.size());
    if (d == 0 || d > max_dim || !bounds.lo.allFinite() || !bounds.hi.allFinite()) return false;
    const Constraints C(G, w, rows, bounds);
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
        if (!regular(lu)) return false;
        x = lu.solve(bB);
        u = lu.transpose().solve(SmallVec(c));  // c = AB' u, u >= 0 (dual feasible)
        const int q = C.most_violated(x, 1e-12);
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
