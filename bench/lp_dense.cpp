// For comparison only: a tiny dense LP written for this shape (a handful of free variables,
// a few hundred rows). Primal active-set method from a feasible start (set_start): move along
// the objective projected onto the null space of the working rows until a row blocks, add
// it; at a point where the objective lies in the span of the working rows, drop the row
// with the most negative multiplier (Bland's rule on ties). The working rows stay linearly
// independent, so d x d solves suffice. Not hardened (no scaling, no anti-degeneracy beyond
// Bland): it is here to measure how far the libraries are from the floor.
#include "lp.hpp"

#include <limits>

namespace empcc::bench {
namespace {

class DenseLp final : public LpSolver {
  public:
    std::string name() const override { return "dense-active-set"; }

  protected:
    LpAnswer solve(const Eigen::VectorXd& c, double threshold) override {
        const int d = static_cast<int>(c.size()), m = static_cast<int>(A_.rows());
        LpAnswer a;
        if (start_.size() != d) {
            ++failures["no start"];
            return a;
        }
        Eigen::VectorXd x = start_;
        for (int i = 0; i < m; ++i)
            if (on_[i] && A_.row(i).dot(x) > rhs_(i) + 1e-12) {
                ++failures["start infeasible"];
                return a;
            }
        std::vector<int> work;
        Eigen::MatrixXd Q(d, d);  // orthonormal basis of the working rows' span (first |W| columns)
        auto rebuild_q = [&] {
            for (size_t k = 0; k < work.size(); ++k) {
                Eigen::VectorXd v = A_.row(work[k]).transpose();
                for (int pass = 0; pass < 2; ++pass)
                    for (size_t l = 0; l < k; ++l)
                        v -= Q.col(static_cast<Eigen::Index>(l)).dot(v) * Q.col(static_cast<Eigen::Index>(l));
                Q.col(static_cast<Eigen::Index>(k)) = v.normalized();
            }
        };
        const int max_iter = 20 * d + 2 * m;
        for (int it = 0; it < max_iter; ++it) {
            const int w = static_cast<int>(work.size());
            Eigen::VectorXd p = c;
            for (int k = 0; k < w; ++k) p -= Q.col(k).dot(p) * Q.col(k);
            if (p.norm() <= 1e-12 * c.norm()) {
                // c in the span of the working rows: multipliers from A_W' y = c.
                Eigen::MatrixXd AW(w, d);
                for (int k = 0; k < w; ++k) AW.row(k) = A_.row(work[k]);
                const Eigen::VectorXd y = AW.transpose().colPivHouseholderQr().solve(c);
                int drop = -1;
                for (int k = 0; k < w; ++k)
                    if (y(k) < -1e-12 && (drop < 0 || y(k) < y(drop) - 1e-12)) drop = k;
                if (drop < 0) {  // optimal
                    a.status = LpAnswer::Optimal;
                    a.x = x;
                    a.value = c.dot(x);
                    a.above = a.value > threshold + tol;
                    return a;
                }
                work.erase(work.begin() + drop);
                rebuild_q();
                continue;
            }
            // Ratio test along p over the rows that are on and not working.
            double tmin = std::numeric_limits<double>::infinity();
            int block = -1;
            const double pn = p.norm();
            for (int i = 0; i < m; ++i) {
                if (!on_[i]) continue;
                const double ap = A_.row(i).dot(p);
                if (ap <= 1e-12 * pn) continue;
                if (std::find(work.begin(), work.end(), i) != work.end()) continue;
                const double t = std::max(0.0, rhs_(i) - A_.row(i).dot(x)) / ap;
                if (t < tmin) tmin = t, block = i;
            }
            if (block < 0) {
                a.status = LpAnswer::Unbounded;
                return a;
            }
            x += tmin * p;
            work.push_back(block);
            rebuild_q();
        }
        ++failures["iteration limit"];
        return a;
    }
};

std::unique_ptr<LpSolver> make_dense() { return std::make_unique<DenseLp>(); }

}  // namespace

void register_dense(std::vector<SolverFactory>& all) { all.push_back({"dense-active-set", false, &make_dense}); }

}  // namespace empcc::bench
