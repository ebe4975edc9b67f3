// Condensed QP (12)-(16) and the online reference solver.
#include "crane/qp.hpp"
#include "reference/reference_qp.hpp"
#include "support/problems.hpp"

#include <cmath>
#include <catch2/catch.hpp>

using namespace empcc;

namespace {
Eigen::Vector4d random_theta(const ParamBox& box) {
    const Eigen::Vector4d r = (Eigen::Vector4d::Random() + Eigen::Vector4d::Ones()) / 2;
    return box.lo + r.cwiseProduct(box.hi - box.lo);
}

Vec4 state_of(const Eigen::Vector4d& theta, double cart_position) {
    return Vec4(cart_position, theta(0), theta(1), theta(2));
}
}  // namespace

TEST_CASE("condensed cost equals the cost (11) evaluated on the simulated outputs") {
    for (const CraneProblem& pb : {test::paper_crane(50), test::paper_crane(10, Tail::Hold, {2, 3, 5})}) {
        const CraneQP qp = build_crane_qp(pb);
        const auto& pr = qp.pred;
        for (int trial = 0; trial < 5; ++trial) {
            const Eigen::Vector4d theta = random_theta(pb.domain);
            const Vec4 x = state_of(theta, 0.0);
            const Eigen::VectorXd U = 150 * Eigen::VectorXd::Random(qp.n_vars());
            const Eigen::VectorXd Y1 = pr.F[PayloadVelocity] * x + pr.G[PayloadVelocity] * U;
            const Eigen::VectorXd Y2 = pr.F[SwayRate] * x + pr.G[SwayRate] * U;
            const Eigen::VectorXd moves = expand_moves(qp, U).head(pb.mpc.c);
            const double J11 = (Y1.array() - theta(3)).matrix().squaredNorm() + pb.mpc.lambda2 * Y2.squaredNorm() +
                               pb.mpc.lambda_u * moves.squaredNorm();
            // (11) = U'MU + 2N'U + J0 with J0 the cost at U = 0.
            const Eigen::VectorXd Y10 = pr.F[PayloadVelocity] * x, Y20 = pr.F[SwayRate] * x;
            const double J0 = (Y10.array() - theta(3)).matrix().squaredNorm() + pb.mpc.lambda2 * Y20.squaredNorm();
            const Eigen::VectorXd N = qp.N_theta * theta;
            CHECK(U.dot(qp.M * U) + 2 * N.dot(U) + J0 == Approx(J11).epsilon(1e-11));
        }
    }
}

TEST_CASE("E U <= D is the cart-velocity limit on the configured steps") {
    CraneProblem pb = test::paper_crane(5);
    pb.mpc.velocity_steps = {1, 2, 3, 10, 40};
    const CraneQP qp = build_crane_qp(pb);
    const Eigen::Vector4d theta = random_theta(pb.domain);
    const Eigen::VectorXd U = 150 * Eigen::VectorXd::Random(qp.n_vars());
    const Eigen::VectorXd Y3 = qp.pred.F[CartVelocity] * state_of(theta, 0) + qp.pred.G[CartVelocity] * U;
    const Eigen::VectorXd lhs = qp.E * U - (qp.D0 + qp.D_theta * theta);
    REQUIRE(lhs.size() == 10);
    for (int r = 0; r < 5; ++r) {
        const int step = pb.mpc.velocity_steps[r];
        CHECK(lhs(r) == Approx(Y3(step - 1) - pb.limits.xdot_max).margin(1e-12));
        CHECK(lhs(5 + r) == Approx(pb.limits.xdot_min - Y3(step - 1)).margin(1e-12));
    }
}

TEST_CASE("the cart position x is not a parameter: N and D do not depend on it") {
    const CraneQP qp = build_crane_qp(test::paper_crane(50));
    const Eigen::Vector4d theta(0.3, 0.05, -0.1, 0.985);
    const Eigen::VectorXd N = qp.N_theta * theta, D = qp.D0 + qp.D_theta * theta;
    for (double x : {0.0, 3.0, -250.0}) {
        CHECK((qp.N_of_state(state_of(theta, x), theta(3)) - N).cwiseAbs().maxCoeff() < 1e-12);
        CHECK((qp.D_of_state(state_of(theta, x)) - D).cwiseAbs().maxCoeff() < 1e-12);
    }
}

TEST_CASE("reference QP: KKT to 1e-8 and all constraints hold, at random theta") {
    for (int c : {5, 50}) {
        const CraneProblem pb = test::paper_crane(c);
        const CraneQP cqp = build_crane_qp(pb);
        const MpQP qp = to_mpqp(cqp, pb.domain);
        for (int trial = 0; trial < (c == 5 ? 40 : 8); ++trial) {
            const Eigen::Vector4d theta = random_theta(pb.domain);
            const QPSolution s = solve_reference_qp(qp, theta);
            INFO("c = " << c << ", theta = " << theta.transpose());
            CHECK(s.kkt_residual() < 1e-8);
            CHECK(s.lambda.minCoeff() >= 0);
            // The exact optimiser is rounded to double once: 1e-12 N is a few ulps of 150 N.
            CHECK(s.U.maxCoeff() <= pb.limits.u_max + 1e-12);
            CHECK(s.U.minCoeff() >= pb.limits.u_min - 1e-12);
            // Cart velocity predicted on every step, from the model, not from the QP rows.
            const Eigen::VectorXd Y3 = cqp.pred.F[CartVelocity] * state_of(theta, 0) + cqp.pred.G[CartVelocity] * s.U;
            CHECK(Y3.maxCoeff() <= pb.limits.xdot_max + 1e-12);
            CHECK(Y3.minCoeff() >= pb.limits.xdot_min - 1e-12);
            // Active rows have zero slack, inactive rows zero multiplier.
            const Eigen::VectorXd slack = qp.b + qp.S * theta - qp.A * s.U;
            for (int r = 0; r < qp.n_rows(); ++r) {
                const bool active = std::find(s.active.begin(), s.active.end(), r) != s.active.end();
                if (active)
                    CHECK(std::abs(slack(r)) < 1e-9);
                else
                    CHECK(s.lambda(r) == 0.0);
            }
        }
    }
}

TEST_CASE("reference QP is optimal where CGAL's default filtered pricing was not") {
    // At this theta (c = 50) CGAL's default pricing stopped at a point whose objective is
    // 2e-5 above the optimum, with stationarity residual 6e-6; exact Dantzig pricing fixes it.
    const CraneProblem pb = test::paper_crane(50);
    const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    const Eigen::Vector4d theta(-0.82397018579019699, -0.059433363452289889, -0.74041910643708853,
                                -0.93885887513815369);
    const QPSolution s = solve_reference_qp(qp, theta);
    CHECK(s.kkt_residual() < 1e-12);
    CHECK(s.objective < -9.540085);  // the suboptimal point had -9.54007
}

TEST_CASE("reference QP: optimum is not improved by feasible perturbations") {
    const CraneProblem pb = test::paper_crane(5);
    const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    const Eigen::Vector4d theta(0.2, -0.1, 0.3, -0.4);
    const QPSolution s = solve_reference_qp(qp, theta);
    const Eigen::VectorXd q = qp.f + qp.F * theta, rhs = qp.b + qp.S * theta;
    int tried = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        const Eigen::VectorXd V = s.U + 2.0 * Eigen::VectorXd::Random(qp.n_vars());
        if (((qp.A * V - rhs).array() > 0).any()) continue;
        ++tried;
        CHECK(0.5 * V.dot(qp.H * V) + q.dot(V) >= s.objective - 1e-12 * std::abs(s.objective));
    }
    CHECK(tried > 20);
}

TEST_CASE("steady state: U = friction force zeroes the tracking cost; u0 tends to it as lambda_u -> 0") {
    // At cart velocity = w1 = v with no sway and a held tail, U_ss = Cc v holds the payload at
    // v, so Y1 = w1 and Y2 = 0 on the whole horizon: the gradient of (12) at U_ss is only the
    // force weight's, M U_ss + N = lambda_u Tc'Tc U_ss. With lambda_u = 1e-6 (paper) this term
    // moves u0 by several newtons (M's smallest eigenvalue is lambda_u itself), and with a zero
    // tail the optimiser front-loads force for the coasting after step c: the README gives
    // the figures, which matter for alpha.
    const double v = 0.985;
    const Eigen::Vector4d theta(v, 0, 0, v);
    double previous_gap = 1e9;
    for (double lambda_u : {1e-6, 1e-8, 1e-10}) {
        CraneProblem pb = test::paper_crane(50, Tail::Hold);
        pb.mpc.lambda_u = lambda_u;
        const CraneQP cqp = build_crane_qp(pb);
        const Eigen::VectorXd Uss = Eigen::VectorXd::Constant(cqp.n_vars(), pb.crane.Cc * v);
        const Eigen::VectorXd grad = cqp.M * Uss + cqp.N_theta * theta;
        // Terms of M Uss are ~1e-3 * 20; their cancellation leaves rounding of ~1e-15.
        CHECK((grad - lambda_u * Uss).cwiseAbs().maxCoeff() < 1e-13);
        const QPSolution s = solve_reference_qp(to_mpqp(cqp, pb.domain), theta);
        const double gap = std::abs(s.U(0) - pb.crane.Cc * v);
        INFO("lambda_u = " << lambda_u << ": u0 = " << s.U(0));
        CHECK(gap < previous_gap);
        previous_gap = gap;
    }
    CHECK(previous_gap < 0.5);  // 19.87 N against 19.7 N at lambda_u = 1e-10
}

TEST_CASE("reference QP on a degenerate problem: duplicated and parallel rows (LICQ fails)") {
    // min 1/2 |U|^2 - (3 theta, theta)'U  s.t.  U0 <= 1 (twice), 2 U0 <= 2, U0 + U1 <= 1.5.
    MpQP qp;
    qp.H = Eigen::Matrix2d::Identity();
    qp.f = Eigen::Vector2d::Zero();
    qp.F = -Eigen::Vector2d(3, 1);  // theta = 3: unconstrained optimum (9, 3)
    qp.A.resize(4, 2);
    qp.A << 1, 0, 1, 0, 2, 0, 1, 1;
    qp.b = Eigen::Vector4d(1, 1, 2, 1.5);
    qp.S = Eigen::Vector4d::Zero();
    const QPSolution s = solve_reference_qp(qp, Eigen::VectorXd::Constant(1, 3.0));
    CHECK(s.U(0) == Approx(1.0).margin(1e-15));
    CHECK(s.U(1) == Approx(0.5).margin(1e-15));
    CHECK(s.active == std::vector<int>{0, 1, 2, 3});  // four active rows, two variables
    CHECK(s.kkt_residual() < 1e-14);
    CHECK(s.lambda.minCoeff() >= 0);
}

TEST_CASE("reference QP is exact in theta: b + S theta is not rounded to double") {
    // min 1/2 U^2 - 2U  s.t.  2U <= 2  and  2U <= (2 - 2^-52) + 2 theta. At theta = 2^-53 + 2^-80
    // the second bound is 2 + 2^-79: in double both bounds round to 2 and tie, exactly only the
    // first is active (the crane's steady-state velocity rows differ at that level).
    MpQP qp;
    qp.H = Eigen::MatrixXd::Identity(1, 1);
    qp.f = Eigen::VectorXd::Constant(1, -2.0);
    qp.F = Eigen::MatrixXd::Zero(1, 1);
    qp.A = Eigen::Vector2d(2, 2);
    qp.b = Eigen::Vector2d(2, 2 - std::ldexp(1.0, -52));
    qp.S = Eigen::Vector2d(0, 2);
    const Eigen::VectorXd theta = Eigen::VectorXd::Constant(1, std::ldexp(1.0, -53) + std::ldexp(1.0, -80));
    REQUIRE(qp.b(1) + qp.S(1, 0) * theta(0) == 2.0);  // the tie that rounding makes
    const QPSolution s = solve_reference_qp(qp, theta);
    CHECK(s.U(0) == 1.0);
    CHECK(s.active == std::vector<int>{0});
    // Just below, the second bound is the tighter one and the only active row.
    const QPSolution below =
        solve_reference_qp(qp, Eigen::VectorXd::Constant(1, std::ldexp(1.0, -53) - std::ldexp(1.0, -80)));
    CHECK(below.active == std::vector<int>{1});
}

TEST_CASE("reference QP reports infeasibility") {
    MpQP qp;
    qp.H = Eigen::MatrixXd::Identity(1, 1);
    qp.f = Eigen::VectorXd::Zero(1);
    qp.F = Eigen::MatrixXd::Zero(1, 1);
    qp.A.resize(2, 1);
    qp.A << 1, -1;
    qp.b = Eigen::Vector2d(-1, -1);  // U <= -1 and U >= 1
    qp.S = Eigen::Vector2d::Zero();
    CHECK_THROWS_WITH(solve_reference_qp(qp, Eigen::VectorXd::Zero(1)), Catch::Contains("infeasible"));
}

TEST_CASE("reference QP from a guess of its active rows (solve_near): the same optimiser as from all rows") {
    // Hints: none (every general row joins once violated), a random handful, and the active
    // rows themselves. The optimiser is unique (H > 0) and exact, so U, the rows with zero
    // slack and the objective must agree bit for bit; the multipliers only need KKT.
    const ReferenceQp ref;
    for (int c : {5, 50}) {
        const CraneProblem pb = test::paper_crane(c);
        const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
        for (int trial = 0; trial < (c == 5 ? 10 : 2); ++trial) {  // few at c = 50: the sanitizer run has them too
            const Eigen::Vector4d theta = random_theta(pb.domain);
            const QpOutcome full = ref.solve(qp, theta);
            REQUIRE(full.optimal());
            std::vector<int> handful;
            for (int r = trial; r < qp.n_rows(); r += 17) handful.push_back(r);
            for (const std::vector<int>& hint : {std::vector<int>{}, handful, full.solution.active}) {
                const QpOutcome near = ref.solve_near(qp, theta, hint);
                INFO("c = " << c << ", theta = " << theta.transpose() << ", hint of " << hint.size() << " rows");
                REQUIRE(near.optimal());
                CHECK(near.solution.U == full.solution.U);
                CHECK(near.solution.active == full.solution.active);
                CHECK(near.solution.objective == full.solution.objective);
                CHECK(near.solution.kkt_residual() < 1e-8);
            }
        }
    }
}

TEST_CASE("reference QP from a guess: degenerate optimum and infeasibility") {
    // The degenerate problem above, hinted with the row U0 + U1 <= 1.5 only.
    MpQP qp;
    qp.H = Eigen::Matrix2d::Identity();
    qp.f = Eigen::Vector2d::Zero();
    qp.F = -Eigen::Vector2d(3, 1);
    qp.A.resize(4, 2);
    qp.A << 1, 0, 1, 0, 2, 0, 1, 1;
    qp.b = Eigen::Vector4d(1, 1, 2, 1.5);
    qp.S = Eigen::Vector4d::Zero();
    const QpOutcome s = ReferenceQp().solve_near(qp, Eigen::VectorXd::Constant(1, 3.0), {3});
    REQUIRE(s.optimal());
    CHECK(s.solution.U == Eigen::Vector2d(1.0, 0.5));
    CHECK(s.solution.active == std::vector<int>{0, 1, 2, 3});
    CHECK(s.solution.kkt_residual() < 1e-14);
    // U <= -1 and U >= 1 (as bounds), and U <= -2 as a general row left out of the hint.
    MpQP bad;
    bad.H = Eigen::MatrixXd::Identity(1, 1);
    bad.f = Eigen::VectorXd::Zero(1);
    bad.F = Eigen::MatrixXd::Zero(1, 1);
    bad.A.resize(3, 1);
    bad.A << 1, -1, 2;
    bad.b = Eigen::Vector3d(-1, -1, -4);
    bad.S = Eigen::Vector3d::Zero();
    CHECK(ReferenceQp().solve_near(bad, Eigen::VectorXd::Zero(1), {}).status == QpStatus::Infeasible);
    // A hint naming a row the QP does not have is a failure, not a read past the end.
    CHECK(ReferenceQp().solve_near(qp, Eigen::VectorXd::Constant(1, 3.0), {4}).status == QpStatus::Failed);
}
