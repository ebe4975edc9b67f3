#include "crane/predict.hpp"

namespace empcc {

Eigen::MatrixXd move_expansion(const MpcSettings& mpc) {
    const int nb = static_cast<int>(mpc.blocks.size());
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(mpc.p, nb);
    int m = 0;
    for (int b = 0; b < nb; ++b)
        for (int i = 0; i < mpc.blocks[b]; ++i) T(m++, b) = 1.0;
    if (mpc.tail == Tail::Hold)
        for (; m < mpc.p; ++m) T(m, nb - 1) = 1.0;
    return T;
}

Prediction predict(const DiscreteModel& model, const MpcSettings& mpc) {
    const int p = mpc.p;
    Prediction pr;
    pr.T = move_expansion(mpc);
    const int nb = static_cast<int>(pr.T.cols());
    for (int i = 0; i < 4; ++i) {
        pr.F[i].resize(p, 4);
        pr.G[i].resize(p, nb);
    }
    // Propagate the state's dependence on x(k) (Phi = Ad^j) and on U (Gamma) step by step:
    // x(k+j) = Ad^j x(k) + Gamma_j U,  Gamma_j = Ad Gamma_{j-1} + Bd T_{j-1}.
    Mat4 Phi = Mat4::Identity();
    Eigen::Matrix<double, 4, Eigen::Dynamic> Gamma = Eigen::MatrixXd::Zero(4, nb);
    for (int j = 0; j < p; ++j) {
        Phi = model.Ad * Phi;
        Gamma = model.Ad * Gamma + model.Bd * pr.T.row(j);
        for (int i = 0; i < 4; ++i) {
            pr.F[i].row(j) = model.C.row(i) * Phi;
            pr.G[i].row(j) = model.C.row(i) * Gamma;
        }
    }
    return pr;
}

}  // namespace empcc
