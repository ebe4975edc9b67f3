#include "lp.hpp"

namespace empcc::bench {

void LpSolver::load(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
    A_ = A;
    rhs_ = b;
    on_.assign(static_cast<size_t>(A.rows()), 1);
    on_load();
}

void LpSolver::set_row(int i, bool on, double rhs) {
    on_[static_cast<size_t>(i)] = on ? 1 : 0;
    rhs_(i) = rhs;
    on_row(i);
}

LpAnswer LpSolver::maximize(const Eigen::VectorXd& c, double threshold) {
    ++lps;
    return solve(c, threshold);
}

std::vector<int> LpSolver::rows_on() const {
    std::vector<int> r;
    for (size_t i = 0; i < on_.size(); ++i)
        if (on_[i]) r.push_back(static_cast<int>(i));
    return r;
}

std::vector<SolverFactory> available_solvers() {
    std::vector<SolverFactory> all;
    register_glpk(all);
    register_clp(all);
    register_cdd(all);
    register_cgal(all);
    register_dense(all);
    return all;
}

}  // namespace empcc::bench
