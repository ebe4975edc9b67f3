// Prediction matrices of eqs. (8)-(10) and (18): Y_i = F_i x(k) + G_i U over the
// prediction horizon p, with control horizon c, move blocking and the tail convention.
#pragma once
#include "crane/crane_file.hpp"
#include "crane/model.hpp"

#include <array>

namespace empcc {

// u(k+m) = (T U)_m for m = 0..p-1, U = one value per block. Inside the control horizon a
// block repeats its value; after it the input is zero (Tail::Zero) or the last block's
// value (Tail::Hold).
Eigen::MatrixXd move_expansion(const MpcSettings& mpc);

struct Prediction {
    // Indexed by Output: F[i] is p x 4 (state to y_i(k+1..k+p)), G[i] is p x n_blocks.
    std::array<Eigen::MatrixXd, 4> F;
    std::array<Eigen::MatrixXd, 4> G;
    Eigen::MatrixXd T;  // move expansion, p x n_blocks
};

Prediction predict(const DiscreteModel& model, const MpcSettings& mpc);

}  // namespace empcc
