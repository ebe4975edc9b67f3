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

// Buffer `which` of this thread, at least size long (kept between LPs: no allocation per LP).
double* scratch(int which, std::size_t size) {
    thread_local std::vector<double> buffers[3];
    buffers[which].resize(size);
    return buffers[which].data();
}

// Constraint q of the LP: rows first (position in `rows`), then x_j <= hi_j, then -x_j <= -lo_j.
// For the violation scan they are also stored divided by 1 + |rhs|, column-major, in scratch.
class Constraints {
  public:
    const int m, d;

    Constraints(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows, const Bounds& bounds)
        : m(static_cast<int>(rows.size())),
          d(static_cast<int>(G.cols())),
          G_(G),
          w_(w),
          rows_(rows),
          bounds_(bounds),
          n_(m + 2 * d),
          a_(scratch(0, static_cast<std::size_t>(n_) * d), n_, d),
          b_(scratch(1, n_), n_),
          v_(scratch(2, n_), n_) {
        a_.setZero();
        for (int q = 0; q < n_; ++q) {
            const double s = 1 / (1 + std::abs(rhs(q)));
            if (q < m)
                for (int j = 0; j < d; ++j) a_(q, j) = G(rows[q], j) * s;
            else
                a_(q, q < m + d ? q - m : q - m - d) = (q < m + d ? 1 : -1) * s;
            b_(q) = rhs(q) * s;
        }
    }
    void normal(int q, SmallVec& out) const {
        if (q < m) {
            out = G_.row(rows_[static_cast<std::size_t>(q)]).transpose();
            return;
        }
        out.setZero(d);
        out(q < m + d ? q - m : q - m - d) = q < m + d ? 1 : -1;
    }
    double rhs(int q) const {
        if (q < m) return w_(rows_[static_cast<std::size_t>(q)]);
        return q < m + d ? bounds_.hi(q - m) : -bounds_.lo(q - m - d);
    }

    // Most violated constraint at x beyond tol (relative to 1 + |rhs|), or -1.
    int most_violated(const SmallVec& x, double tol) {
        v_.noalias() = a_ * x;
        v_ -= b_;
        int worst_q = -1;
        double worst = tol;
        for (int q = 0; q < n_; ++q)
            if (v_(q) > worst) {
                worst = v_(q);
                worst_q = q;
            }
        return worst_q;
    }

  private:
    const Eigen::MatrixXd& G_;
    const Eigen::VectorXd& w_;
    const std::vector<int>& rows_;
    const Bounds& bounds_;
    const int n_;
    Eigen::Map<Eigen::MatrixXd> a_;
    Eigen::Map<Eigen::VectorXd> b_, v_;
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
    Constraints C(G, w, rows, bounds);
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
