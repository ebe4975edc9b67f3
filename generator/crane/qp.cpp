#include "crane/qp.hpp"

#include "core/error.hpp"

#include <string>

namespace empcc {

namespace {

// Rows of a p-row matrix at the given 1-based steps.
Eigen::MatrixXd rows_at(const Eigen::MatrixXd& X, const std::vector<int>& steps) {
    Eigen::MatrixXd R(static_cast<Eigen::Index>(steps.size()), X.cols());
    for (size_t r = 0; r < steps.size(); ++r) R.row(static_cast<Eigen::Index>(r)) = X.row(steps[r] - 1);
    return R;
}

}  // namespace

CraneQP build_crane_qp(const CraneProblem& problem) {
    return build_crane_qp(problem, discretise_zoh(linearise(problem.crane), problem.mpc.Ts));
}

CraneQP build_crane_qp(const CraneProblem& problem, const DiscreteModel& model) {
    const MpcSettings& mpc = problem.mpc;
    CraneQP qp;
    qp.model = model;
    qp.pred = predict(model, mpc);
    qp.velocity_steps = mpc.velocity_steps;
    qp.u_min = problem.limits.u_min;
    qp.u_max = problem.limits.u_max;
    qp.lambda2 = mpc.lambda2;

    qp.X_theta.setZero();
    qp.X_theta(1, 0) = qp.X_theta(2, 1) = qp.X_theta(3, 2) = 1.0;

    const auto& F = qp.pred.F;
    const auto& G = qp.pred.G;
    const Eigen::MatrixXd& G1 = G[PayloadVelocity];
    const Eigen::MatrixXd& G2 = G[SwayRate];
    const Eigen::MatrixXd Tc = qp.pred.T.topRows(mpc.c);  // the c moves U stands for

    // (13): the cost (11) is U'MU + 2N'U + const, whose minimiser is that of (12).
    qp.M = G1.transpose() * G1 + mpc.lambda2 * G2.transpose() * G2 + mpc.lambda_u * Tc.transpose() * Tc;
    qp.M = (0.5 * (qp.M + qp.M.transpose())).eval();  // exactly symmetric, as files store it

    // (14): Y1 - w1 = F1 X_theta theta - 1 w1 + G1 U.
    Eigen::MatrixXd Phi1 = F[PayloadVelocity] * qp.X_theta;
    Phi1.col(3).array() -= 1.0;
    qp.N_theta = G1.transpose() * Phi1 + mpc.lambda2 * G2.transpose() * F[SwayRate] * qp.X_theta;

    // (15)-(16) on the configured steps only.
    const Eigen::MatrixXd G3 = rows_at(G[CartVelocity], mpc.velocity_steps);
    const Eigen::MatrixXd F3 = rows_at(F[CartVelocity], mpc.velocity_steps) * qp.X_theta;
    const Eigen::Index nv = G3.rows();
    qp.E.resize(2 * nv, G3.cols());
    qp.E << G3, -G3;
    qp.D0.resize(2 * nv);
    qp.D0 << Eigen::VectorXd::Constant(nv, problem.limits.xdot_max),
        Eigen::VectorXd::Constant(nv, -problem.limits.xdot_min);
    qp.D_theta.resize(2 * nv, 4);
    qp.D_theta << -F3, F3;

    if (Eigen::LLT<Eigen::MatrixXd>(qp.M).info() != Eigen::Success)
        throw InputError(problem.source +
                         ": mpc.lambda2, mpc.lambda_u: the QP Hessian M of (13) is not positive "
                         "definite (raise mpc.lambda_u above " +
                         std::to_string(mpc.lambda_u) + ")");
    return qp;
}

Eigen::VectorXd CraneQP::N_of_state(const Vec4& x, double w1) const {
    const Eigen::VectorXd r1 = pred.F[PayloadVelocity] * x - Eigen::VectorXd::Constant(pred.F[0].rows(), w1);
    return pred.G[PayloadVelocity].transpose() * r1 + lambda2 * pred.G[SwayRate].transpose() * (pred.F[SwayRate] * x);
}

Eigen::VectorXd CraneQP::D_of_state(const Vec4& x) const {
    const Eigen::VectorXd F3x = rows_at(pred.F[CartVelocity], velocity_steps) * x;
    const Eigen::Index nv = F3x.size();
    Eigen::VectorXd D(2 * nv);
    D << D0.head(nv) - F3x, D0.tail(nv) + F3x;
    return D;
}

MpQP to_mpqp(const CraneQP& qp, const ParamBox& domain) {
    const int n = qp.n_vars();
    const Eigen::Index ne = qp.E.rows(), nv = ne / 2;
    MpQP m;
    m.H = qp.M;
    m.f = Eigen::VectorXd::Zero(n);
    m.F = qp.N_theta;
    m.A.resize(ne + 2 * n, n);
    m.A << qp.E, Eigen::MatrixXd::Identity(n, n), -Eigen::MatrixXd::Identity(n, n);
    m.b.resize(ne + 2 * n);
    m.b << qp.D0, Eigen::VectorXd::Constant(n, qp.u_max), Eigen::VectorXd::Constant(n, -qp.u_min);
    m.S = Eigen::MatrixXd::Zero(ne + 2 * n, 4);
    m.S.topRows(ne) = qp.D_theta;
    m.theta_box = domain;
    for (Eigen::Index r = 0; r < nv; ++r) m.row_names.push_back("xdot_max@k+" + std::to_string(qp.velocity_steps[r]));
    for (Eigen::Index r = 0; r < nv; ++r) m.row_names.push_back("xdot_min@k+" + std::to_string(qp.velocity_steps[r]));
    for (int i = 0; i < n; ++i) m.row_names.push_back("u_max@U" + std::to_string(i));
    for (int i = 0; i < n; ++i) m.row_names.push_back("u_min@U" + std::to_string(i));
    return m;
}

Eigen::VectorXd expand_moves(const CraneQP& qp, const Eigen::VectorXd& U) { return qp.pred.T * U; }

}  // namespace empcc
