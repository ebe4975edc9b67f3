// Internal: the small LPs of the mpQP engine, in few variables (theta and a radius).
#pragma once
#include <Eigen/Dense>

#include <vector>

namespace empcc::lp {

enum class Status { Optimal, Infeasible, Unbounded, Failed };

struct Result {
    Status status = Status::Failed;
    double value = 0;
    Eigen::VectorXd x;
};

// max c'x  s.t.  G_i x <= w_i for i in rows, x free. One call, no state: safe across threads.
// GLPK's dual simplex (presolver off, default tolerances: bench/bench_lp.cpp measured these
// as the fast and reliable choice); any status other than optimal is re-solved exactly.
Result maximize(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                const Eigen::VectorXd& c);

// The same LP solved exactly (CGAL, Gmpzf) on the double data: for close calls.
Result maximize_exact(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                      const Eigen::VectorXd& c);

}  // namespace empcc::lp
