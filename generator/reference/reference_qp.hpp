// The online QP reference: solves one instance of the mpQP at a given theta with CGAL's
// exact QP solver (arithmetic on Gmpzf, exact for double inputs). It shares no code with
// the explicit engine, so it is the yardstick of every equivalence test.
#pragma once
#include "core/oracle.hpp"

namespace empcc {

class ReferenceQp final : public QpOracle {
  public:
    // Infeasible where the feasible set at theta is empty; Failed if CGAL reaches no optimum
    // (unbounded) or its rounded solution fails the KKT self-check.
    QpOutcome solve(const MpQP& qp, const Eigen::VectorXd& theta) const override;
    QpOutcome solve_near(const MpQP& qp, const Eigen::VectorXd& theta, const std::vector<int>& rows) const override;
};

// The one ReferenceQp, for callers that pass the oracle on (engine, checks).
const QpOracle& reference_oracle();

// The optimum, or NumericalError with the outcome's message (infeasible or failed): for
// callers to which either is a failure (the qp command, alpha, the online MPC).
QPSolution solve_reference_qp(const MpQP& qp, const Eigen::VectorXd& theta);

}  // namespace empcc
