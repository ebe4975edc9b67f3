// The exact QP at one parameter value, as the engine and the checks see it: an interface, so
// that the engine does not depend on the solver it is checked against (reference/ is one
// implementation; a test can pass another). Outcomes are a status, not exceptions.
#pragma once
#include "core/problem.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace empcc {

struct QPSolution {
    Eigen::VectorXd U;  // optimiser (rounded from the exact rational solution)
    Eigen::VectorXd lambda;  // multipliers, one per row of A (>= 0, zero off the active set)
    std::vector<int> active;  // rows with exactly zero slack at the exact optimiser
    double objective = 0;  // 1/2 U'HU + q'U
    // KKT residuals, each relative to the size of the terms it balances:
    double stationarity = 0;  // |HU + q + A'lambda|_inf / (1 + |HU|_inf + |q|_inf + |A'lambda|_inf)
    double primal = 0;  // max(0, AU - b - S theta)_inf / (1 + |b + S theta|_inf)
    double complementarity = 0;  // max |lambda_i * slack_i| / (1 + |q|_inf * |U|_inf)
    double kkt_residual() const;
    // The rows with positive exact multipliers: the optimal active set of a critical region.
    std::vector<std::uint16_t> optimal_active_set() const;
};

// sol's objective and KKT residuals from its U and lambda, for qp at theta (the definitions
// above): the reference QP checks its rounded solution with them, and the sampled check a
// region's law with the fast QP's multipliers.
void set_kkt_residuals(const MpQP& qp, const Eigen::VectorXd& theta, QPSolution& sol);

enum class QpStatus { Optimal, Infeasible, Failed };

struct QpOutcome {
    QpStatus status = QpStatus::Failed;
    QPSolution solution;  // valid when status is Optimal
    std::string message;  // what went wrong otherwise, with theta
    bool optimal() const { return status == QpStatus::Optimal; }
};

class QpOracle {
  public:
    virtual ~QpOracle() = default;
    // The QP of qp at theta; safe to call from several threads at once.
    virtual QpOutcome solve(const MpQP& qp, const Eigen::VectorXd& theta) const = 0;
    // The same optimiser, found from rows likely active at it (the others join as they are
    // found violated); the multipliers of a degenerate optimum may differ from solve's.
    virtual QpOutcome solve_near(const MpQP& qp, const Eigen::VectorXd& theta, const std::vector<int>& /*rows*/) const {
        return solve(qp, theta);
    }
};

}  // namespace empcc
