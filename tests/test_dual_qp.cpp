// The engine's Goldfarb-Idnani solver against the exact reference.
#include "numerics/dual_qp.hpp"
#include "core/error.hpp"
#include "crane/qp.hpp"
#include "reference/reference_qp.hpp"
#include "support/problems.hpp"

#include <catch2/catch.hpp>

using namespace empcc;

TEST_CASE("dual active-set QP matches the exact reference on the crane QP") {
    for (int c : {5, 50}) {
        const CraneProblem pb = test::paper_crane(c);
        const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
        const DualQP dq(qp.H, qp.A);
        int compared = 0;
        for (int trial = 0; trial < (c == 5 ? 300 : 20); ++trial) {
            const Eigen::Vector4d r = (Eigen::Vector4d::Random() + Eigen::Vector4d::Ones()) / 2;
            const Eigen::Vector4d theta = pb.domain.lo + r.cwiseProduct(pb.domain.hi - pb.domain.lo);
            const DualQP::Result g = dq.solve(qp.f + qp.F * theta, qp.b + qp.S * theta);
            QPSolution ref;
            try {
                ref = solve_reference_qp(qp, theta);
            } catch (const NumericalError&) {  // infeasible theta (c = 5, zero tail: box corners)
                CHECK_FALSE(g.feasible);
                continue;
            }
            INFO("c = " << c << ", theta = " << theta.transpose());
            REQUIRE(g.feasible);
            ++compared;
            // U is O(150 N); 1e-8 N is what double arithmetic on this conditioning gives.
            CHECK((g.U - ref.U).cwiseAbs().maxCoeff() < 1e-8);
            CHECK(g.working == ref.active);  // random theta: strictly complementary, LICQ
            CHECK((g.lambda.array() >= 0).all());
        }
        CHECK(compared > 0);
    }
}

TEST_CASE("dual active-set QP keeps a linearly independent working set under LICQ failure") {
    // Same degenerate problem as the reference test: four rows active, two variables.
    Eigen::MatrixXd H = Eigen::Matrix2d::Identity(), A(4, 2);
    A << 1, 0, 1, 0, 2, 0, 1, 1;
    const DualQP dq(H, A);
    const DualQP::Result g = dq.solve(-Eigen::Vector2d(9, 3), Eigen::Vector4d(1, 1, 2, 1.5));
    REQUIRE(g.feasible);
    CHECK(g.U(0) == Approx(1.0).margin(1e-14));
    CHECK(g.U(1) == Approx(0.5).margin(1e-14));
    CHECK(g.working.size() == 2);  // one of the three parallel rows, plus U0 + U1 <= 1.5
    CHECK(g.working.back() == 3);
}

TEST_CASE("dual active-set QP detects infeasibility") {
    Eigen::MatrixXd H = Eigen::MatrixXd::Identity(1, 1), A(2, 1);
    A << 1, -1;
    const DualQP dq(H, A);
    CHECK_FALSE(dq.solve(Eigen::VectorXd::Zero(1), Eigen::Vector2d(-1, -1)).feasible);
}
