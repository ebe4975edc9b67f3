#include "core/oracle.hpp"

#include <algorithm>

namespace empcc {

double QPSolution::kkt_residual() const { return std::max({stationarity, primal, complementarity}); }

namespace {
double inf_norm(const Eigen::VectorXd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }
}  // namespace

void set_kkt_residuals(const MpQP& qp, const Eigen::VectorXd& theta, QPSolution& sol) {
    const Eigen::VectorXd q = qp.f + qp.F * theta, rhs = qp.b + qp.S * theta;
    const Eigen::VectorXd HU = qp.H * sol.U, Atl = qp.A.transpose() * sol.lambda, slack = rhs - qp.A * sol.U;
    sol.objective = 0.5 * sol.U.dot(HU) + q.dot(sol.U);
    sol.stationarity = inf_norm(HU + q + Atl) / (1 + inf_norm(HU) + inf_norm(q) + inf_norm(Atl));
    sol.primal = slack.size() ? std::max(0.0, -slack.minCoeff()) / (1 + inf_norm(rhs)) : 0.0;
    sol.complementarity =
        slack.size() ? inf_norm(sol.lambda.cwiseProduct(slack)) / (1 + inf_norm(q) * inf_norm(sol.U)) : 0.0;
}

std::vector<std::uint16_t> QPSolution::optimal_active_set() const {
    std::vector<std::uint16_t> W;
    for (int a : active)
        if (lambda(a) > 0) W.push_back(static_cast<std::uint16_t>(a));
    return W;
}

}  // namespace empcc
