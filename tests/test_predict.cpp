// Prediction matrices (8)-(10), (18) against a step-by-step simulation.
#include "crane/predict.hpp"
#include "crane/qp.hpp"
#include "support/problems.hpp"

#include <catch2/catch.hpp>

using namespace empcc;

namespace {
// Simulates x(k+1) = Ad x + Bd u for the expanded move sequence and stacks the outputs.
Eigen::MatrixXd simulate_outputs(const DiscreteModel& d, Vec4 x, const Eigen::VectorXd& u) {
    Eigen::MatrixXd Y(u.size(), 4);
    for (Eigen::Index j = 0; j < u.size(); ++j) {
        x = d.Ad * x + d.Bd * u(j);
        Y.row(j) = (d.C * x).transpose();
    }
    return Y;
}

void check_against_simulation(const CraneProblem& pb) {
    const DiscreteModel d = discretise_zoh(linearise(pb.crane), pb.mpc.Ts);
    const Prediction pr = predict(d, pb.mpc);
    REQUIRE(pr.T.rows() == pb.mpc.p);
    REQUIRE(pr.T.cols() == static_cast<Eigen::Index>(pb.mpc.blocks.size()));
    for (int trial = 0; trial < 5; ++trial) {
        const Vec4 x = Vec4::Random();
        const Eigen::VectorXd U = 150 * Eigen::VectorXd::Random(pr.T.cols());
        const Eigen::MatrixXd Y = simulate_outputs(d, x, pr.T * U);
        for (int i = 0; i < 4; ++i) {
            const Eigen::VectorXd pred = pr.F[i] * x + pr.G[i] * U;
            // Outputs are O(10) m or m/s; 1e-10 allows the rounding of 100 products.
            CHECK((pred - Y.col(i)).cwiseAbs().maxCoeff() < 1e-10);
        }
    }
}
}  // namespace

TEST_CASE("F x + G U equals a step-by-step simulation, zero tail") {
    check_against_simulation(test::paper_crane(50, Tail::Zero));
    check_against_simulation(test::paper_crane(5, Tail::Zero));
}

TEST_CASE("F x + G U equals a step-by-step simulation, held tail") {
    check_against_simulation(test::paper_crane(5, Tail::Hold));
}

TEST_CASE("F x + G U equals a step-by-step simulation, move blocking") {
    check_against_simulation(test::paper_crane(50, Tail::Zero, std::vector<int>(5, 10)));
    check_against_simulation(test::paper_crane(50, Tail::Hold, {1, 2, 7, 15, 25}));
}

TEST_CASE("move expansion: blocks repeat, tail is zero or the last block") {
    CraneProblem pb = test::paper_crane(6, Tail::Zero, {1, 2, 3});
    pb.mpc.p = 8;
    const Eigen::VectorXd U = (Eigen::VectorXd(3) << 1, 2, 3).finished();
    const Eigen::VectorXd uz = move_expansion(pb.mpc) * U;
    CHECK(uz == (Eigen::VectorXd(8) << 1, 2, 2, 3, 3, 3, 0, 0).finished());
    pb.mpc.tail = Tail::Hold;
    const Eigen::VectorXd uh = move_expansion(pb.mpc) * U;
    CHECK(uh == (Eigen::VectorXd(8) << 1, 2, 2, 3, 3, 3, 3, 3).finished());
}

TEST_CASE("cart position has no influence on the velocity predictions") {
    const CraneProblem pb = test::paper_crane(50);
    const DiscreteModel d = discretise_zoh(linearise(pb.crane), pb.mpc.Ts);
    const Prediction pr = predict(d, pb.mpc);
    for (int i : {PayloadVelocity, SwayRate, CartVelocity}) CHECK(pr.F[i].col(0).cwiseAbs().maxCoeff() == 0.0);
    // ... but the overshoot prediction (18) sees it, one to one.
    CHECK(pr.F[PayloadPosition].col(0).isOnes());
}
