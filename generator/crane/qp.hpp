// The condensed MPC problem (11)-(16) as a parametric QP in
// theta = (cart velocity, sway angle, sway rate, w1).
//
// The cart position x does not enter: A has a zero first column, so Ad e1 = e1 and
// C1 e1 = C2 e1 = C3 e1 = 0, i.e. the first columns of F1, F2, F3 vanish. Only the
// overshoot prediction F0 (eq. 18) sees x, which is why theta has four entries.
#pragma once
#include "crane/crane_file.hpp"
#include "crane/model.hpp"
#include "crane/predict.hpp"

namespace empcc {

// The coordinate of theta that is the operator's reference w1.
constexpr int crane_reference_index = 3;

struct CraneQP {
    DiscreteModel model;
    Prediction pred;
    // x(k) = X_theta * theta (cart position 0; w1 is not a state).
    Eigen::Matrix4d X_theta;
    Eigen::MatrixXd M;  // (13)  G1'G1 + lambda2 G2'G2 + lambda_u T_c'T_c
    Eigen::MatrixXd N_theta;  // (14)  N = N_theta * theta
    Eigen::MatrixXd E;  // (15)  rows of +-G3 on the constrained steps
    Eigen::VectorXd D0;  // (16)  D = D0 + D_theta * theta
    Eigen::MatrixXd D_theta;
    std::vector<int> velocity_steps;  // 1-based steps of the rows of E (first half)
    double u_min = 0, u_max = 0;
    double lambda2 = 0;

    int n_vars() const { return static_cast<int>(M.rows()); }
    // N of (14) from a full state x(k) = (x, xdot, theta, thetadot) and the reference w1.
    Eigen::VectorXd N_of_state(const Vec4& x, double w1) const;
    // D of (16) from a full state.
    Eigen::VectorXd D_of_state(const Vec4& x) const;
};

// Builds (12)-(16) for a crane file: ZOH model, predictions, condensed matrices.
// Throws InputError naming mpc.lambda2 and mpc.lambda_u if M is not positive definite (e.g.
// lambda_u = 0 with blocking that leaves a move unobserved).
CraneQP build_crane_qp(const CraneProblem& problem);
CraneQP build_crane_qp(const CraneProblem& problem, const DiscreteModel& model);

// (12) in standard mpQP form: H = M, f = 0, F = N_theta, rows [E; I; -I] with
// b = [D0; u_max; -u_min], S = [D_theta; 0; 0]; theta box from the file's domain.
MpQP to_mpqp(const CraneQP& qp, const ParamBox& domain);

// Full input sequence u(k..k+p-1) of a decision vector U.
Eigen::VectorXd expand_moves(const CraneQP& qp, const Eigen::VectorXd& U);

}  // namespace empcc
