// The engine's own QP at one theta: Goldfarb-Idnani's dual active-set method on
// min 1/2 U'HU + q'U s.t. A U <= r. H is fixed for the whole mpQP, so its inverse is
// computed once; a solve then costs one small (|W| x |W|) factorisation per step.
// The working set it returns is linearly independent with lambda >= 0: the active set
// of a critical region. It is not the reference of any test (that is reference_qp).
#pragma once
#include <Eigen/Dense>

#include <vector>

namespace empcc {

class DualQP {
  public:
    DualQP(const Eigen::MatrixXd& H, const Eigen::MatrixXd& A);

    struct Result {
        bool feasible = false;
        Eigen::VectorXd U;
        std::vector<int> working;  // linearly independent active rows, ascending
        Eigen::VectorXd lambda;  // multipliers of `working`, same order
        int iterations = 0;
    };
    // feas_tol: a row counts as violated when A_i U - r_i > feas_tol * (1 + |r_i|).
    Result solve(const Eigen::VectorXd& q, const Eigen::VectorXd& r, double feas_tol = 1e-11) const;

  private:
    Eigen::MatrixXd Hinv_;  // H^{-1}
    Eigen::MatrixXd A_;
    Eigen::MatrixXd HinvAt_;  // H^{-1} A' (n x m), the only products the iterations need
    Eigen::MatrixXd AHinvAt_;  // A H^{-1} A' (m x m)
};

}  // namespace empcc
