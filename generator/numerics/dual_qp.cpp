#include "numerics/dual_qp.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace empcc {

DualQP::DualQP(const Eigen::MatrixXd& H, const Eigen::MatrixXd& A) : A_(A) {
    const Eigen::LLT<Eigen::MatrixXd> llt(H);
    if (llt.info() != Eigen::Success) throw NumericalError("DualQP: H is not positive definite");
    Hinv_ = llt.solve(Eigen::MatrixXd::Identity(H.rows(), H.cols()));
    HinvAt_ = Hinv_ * A.transpose();
    AHinvAt_ = A * HinvAt_;
}

DualQP::Result DualQP::solve(const Eigen::VectorXd& q, const Eigen::VectorXd& r, double feas_tol) const {
    const Eigen::Index m = A_.rows();
    Result res;
    res.U = -Hinv_ * q;  // unconstrained optimum: dual feasible with W empty
    std::vector<int> W;
    std::vector<double> lam;
    const int max_iter = 10 * static_cast<int>(m + A_.cols()) + 10;

    while (res.iterations < max_iter) {
        // Most violated row p (relative to its right-hand side).
        int p = -1;
        double worst = 0;
        for (Eigen::Index i = 0; i < m; ++i) {
            const double v = (A_.row(i).dot(res.U) - r(i)) / (1 + std::abs(r(i)));
            if (v > feas_tol && v > worst && std::find(W.begin(), W.end(), i) == W.end()) {
                worst = v;
                p = static_cast<int>(i);
            }
        }
        if (p < 0) {
            res.feasible = true;
            break;
        }
        // Raise lambda_p from 0 until row p is tight, dropping rows whose multiplier hits 0.
        double lam_p = 0;
        while (true) {
            ++res.iterations;
            const Eigen::Index k = static_cast<Eigen::Index>(W.size());
            // S = A_W H^-1 A_W', dlam = -S^-1 A_W H^-1 a_p, z = -H^-1 (a_p + A_W' dlam).
            Eigen::MatrixXd S(k, k);
            Eigen::VectorXd c(k);
            for (Eigen::Index i = 0; i < k; ++i) {
                c(i) = AHinvAt_(W[i], p);
                for (Eigen::Index j = 0; j < k; ++j) S(i, j) = AHinvAt_(W[i], W[j]);
            }
            const Eigen::VectorXd dlam = k ? Eigen::VectorXd(-S.ldlt().solve(c)) : Eigen::VectorXd();
            Eigen::VectorXd z = -HinvAt_.col(p);
            for (Eigen::Index i = 0; i < k; ++i) z -= HinvAt_.col(W[i]) * dlam(i);
            const double slope = A_.row(p).dot(z);  // d(A_p U)/dt, < 0 unless a_p in span(A_W)
            const double viol = A_.row(p).dot(res.U) - r(p);
            const bool dependent = !(slope < -1e-14 * (1 + AHinvAt_(p, p)));
            const double t_full = dependent ? std::numeric_limits<double>::infinity() : viol / -slope;
            // Partial step: the first multiplier of W to reach zero.
            double t_part = std::numeric_limits<double>::infinity();
            int block = -1;
            for (Eigen::Index i = 0; i < k; ++i)
                if (dlam(i) < 0 && lam[i] / -dlam(i) < t_part) {
                    t_part = lam[i] / -dlam(i);
                    block = static_cast<int>(i);
                }
            const double t = std::min(t_full, t_part);
            if (!std::isfinite(t)) return res;  // a_p dependent and no multiplier can give: infeasible
            if (!dependent) res.U += t * z;
            for (Eigen::Index i = 0; i < k; ++i) lam[i] += t * dlam(i);
            lam_p += t;
            if (t == t_full) {
                W.push_back(p);
                lam.push_back(lam_p);
                break;
            }
            W.erase(W.begin() + block);
            lam.erase(lam.begin() + block);
        }
    }
    // Cycling is not expected (every full step raises the dual objective); say so loudly
    // rather than pass an unfinished solve off as infeasibility.
    if (!res.feasible) throw NumericalError("DualQP: no convergence in " + std::to_string(max_iter) + " steps");
    // Report the working set in ascending row order.
    std::vector<int> order(W.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return W[a] < W[b]; });
    res.lambda.resize(static_cast<Eigen::Index>(W.size()));
    for (size_t i = 0; i < order.size(); ++i) {
        res.working.push_back(W[order[i]]);
        res.lambda(static_cast<Eigen::Index>(i)) = lam[order[i]];
    }
    return res;
}

}  // namespace empcc
