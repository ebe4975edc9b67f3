// The online QP reference: solves one instance of the mpQP at a given theta with CGAL's
// exact QP solver (arithmetic on Gmpzf, exact for double inputs). It shares no code with
// the explicit engine, so it is the yardstick of every equivalence test.
#pragma once
#include "empcc/config.hpp"

#include <cstdint>
#include <vector>

namespace empcc {

struct QPSolution {
    Eigen::VectorXd U;         // optimiser (rounded from the exact rational solution)
    Eigen::VectorXd lambda;    // multipliers, one per row of A (>= 0, zero off the active set)
    std::vector<int> active;   // rows with exactly zero slack at the exact optimiser
    double objective = 0;      // 1/2 U'HU + q'U
    // KKT residuals, each relative to the size of the terms it balances:
    double stationarity = 0;   // |HU + q + A'lambda|_inf / (1 + |HU|_inf + |q|_inf + |A'lambda|_inf)
    double primal = 0;         // max(0, AU - b - S theta)_inf / (1 + |b + S theta|_inf)
    double complementarity = 0;// max |lambda_i * slack_i| / (1 + |q|_inf * |U|_inf)
    double kkt_residual() const;
    // The rows with positive exact multipliers: the optimal active set of a critical region.
    std::vector<std::uint16_t> optimal_active_set() const;
};

// Throws NumericalError if the QP is infeasible at theta (or unbounded).
QPSolution solve_reference_qp(const MpQP& qp, const Eigen::VectorXd& theta);

}  // namespace empcc
