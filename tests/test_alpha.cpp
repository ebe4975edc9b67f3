// Velocity step alpha, problem (19): Ipopt against the bracketing search, the paper value,
// the dx_max -> alpha table and the reachable range.
#include "crane/alpha.hpp"
#include "core/error.hpp"
#include "support/problems.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

using namespace empcc;

namespace {
constexpr double paper_alpha = 0.985095325;  // what we compute, pinned (README, issue 3)
}  // namespace

TEST_CASE("alpha: Ipopt and the bracketing search agree to 1e-6 m/s (c = 5, zero and held tail)") {
    for (Tail tail : {Tail::Zero, Tail::Hold}) {
        const ReleaseProblem rp = release_problem(test::paper_crane(5, tail));
        for (double dx : {0.05, 0.2, 0.5}) {
            const AlphaResult r = solve_alpha(rp, dx);
            INFO("tail " << (tail == Tail::Zero ? "zero" : "hold") << ", dx_max = " << dx);
            CHECK(r.ipopt.status == "Solve_Succeeded");
            CHECK(std::abs(r.ipopt.alpha - r.bracketing.alpha) < 1e-6);
            CHECK(r.ipopt.complementarity <= r.ipopt.eps);
            CHECK(std::abs(r.ipopt.overshoot - dx) < 1e-9);  // active: met with equality
        }
    }
}

TEST_CASE("alpha: the overshoot at alpha equals dx_max when the limit is active") {
    const ReleaseProblem rp = release_problem(test::paper_crane(5));
    for (double dx : {0.01, 0.1, 0.3, 0.6}) {
        const RootSearch r = alpha_by_bracketing(rp, dx);
        INFO("dx_max = " << dx);
        CHECK(std::abs(predicted_overshoot(rp, r.alpha).max - dx) < 1e-9);
        CHECK(std::abs(r.f) < 1e-9);
    }
}

// The c = 50 solve costs ~2 s (Ipopt), so one test case checks everything about it.
TEST_CASE("alpha: the paper's 0.9850 (Table I, (20)-(22), Ts = 0.01, p = 100, c = 50, zero tail)") {
    const ReleaseProblem rp = release_problem(test::paper_crane(50));
    const AlphaResult r = solve_alpha(rp, 0.5);
    CHECK(r.alpha == Approx(paper_alpha).margin(1e-6));
    CHECK(std::abs(r.alpha - 0.9850) <= 0.0005);
    // Both methods, the limit met with equality, the horizon sees the whole overshoot
    // (assumption (i) of section IV).
    CHECK(r.ipopt.status == "Solve_Succeeded");
    CHECK(std::abs(r.ipopt.alpha - r.bracketing.alpha) < 1e-6);
    CHECK(r.ipopt.complementarity <= r.ipopt.eps);
    CHECK(r.limit_active);
    CHECK(std::abs(r.at_alpha.max - 0.5) < 1e-9);
    CHECK(r.at_alpha.peak_step < 100);
    // Active rows at the release state are the reference QP's, by name; stopping from
    // 0.985 m/s brakes at the force limit first.
    const QPSolution s = solve_reference_qp(rp.qp, release_theta(r.alpha));
    REQUIRE(r.active_rows.size() == s.active.size());
    for (size_t i = 0; i < s.active.size(); ++i) CHECK(r.active_rows[i] == rp.qp.row_names[s.active[i]]);
    CHECK(std::find(r.active_rows.begin(), r.active_rows.end(), "u_min@U0") != r.active_rows.end());
}

TEST_CASE("alpha: above the reachable overshoot the limit is inactive and alpha = xdot_max") {
    const ReleaseProblem rp = release_problem(test::paper_crane(5));
    const double top = predicted_overshoot(rp, rp.xdot_max).max;
    const AlphaResult r = solve_alpha(rp, 1.5 * top);
    CHECK_FALSE(r.limit_active);
    CHECK(r.alpha == rp.xdot_max);
    CHECK(r.ipopt.alpha == Approx(rp.xdot_max).margin(1e-9));
    CHECK(r.reachable == Approx(top).epsilon(1e-15));
}

TEST_CASE("alpha: dx_max <= 0 or a table outside the reachable range is an InputError naming the range") {
    const ReleaseProblem rp = release_problem(test::paper_crane(5));
    const std::string top = [&] {
        std::ostringstream s;
        s.precision(9);
        s << predicted_overshoot(rp, rp.xdot_max).max;
        return s.str();
    }();
    for (double dx : {0.0, -0.1, std::nan("")}) {
        INFO("dx_max = " << dx);
        CHECK_THROWS_AS(solve_alpha(rp, dx), InputError);
        CHECK_THROWS_WITH(alpha_by_bracketing(rp, dx), Catch::Contains("(0, " + top + "] m"));
        CHECK_THROWS_WITH(alpha_by_ipopt(rp, dx), Catch::Contains("(0, " + top + "] m"));
    }
    CHECK_THROWS_WITH(alpha_table(rp, 10, 5.0), Catch::Contains("reachable range (0, " + top + ") m"));
    CHECK_THROWS_AS(alpha_table(rp, 1), InputError);
}

TEST_CASE("alpha table: monotone dx_max -> alpha, every entry checked against the reference") {
    const ReleaseProblem rp = release_problem(test::paper_crane(5));
    const std::vector<AlphaTableEntry> table = alpha_table(rp, 25);
    REQUIRE(table.size() == 25);
    CHECK(table.front().dx_max == 0.05);
    CHECK(table.back().alpha == rp.xdot_max);
    for (size_t j = 0; j < table.size(); ++j) {
        INFO("entry " << j << ": dx_max = " << table[j].dx_max << ", alpha = " << table[j].alpha);
        CHECK(std::abs(predicted_overshoot(rp, table[j].alpha).max - table[j].dx_max) < 1e-9);
        if (j > 0) {
            CHECK(table[j].dx_max > table[j - 1].dx_max);
            CHECK(table[j].alpha > table[j - 1].alpha);
        }
    }
}

TEST_CASE("alpha: an overshoot that decreases in alpha is reported, not bracketed blindly") {
    // One input U = min(alpha, 0.5) (H = 1, q = -alpha, U <= 0.5) and DeltaX = -alpha + 3 U:
    // 2 alpha up to 0.5, then 1.5 - alpha. With dx_max = 0.2, f changes sign on [0, 1.2] but
    // is not monotone, so the root need not be the largest feasible alpha.
    ReleaseProblem rp;
    rp.qp.H = Eigen::MatrixXd::Identity(1, 1);
    rp.qp.f = Eigen::VectorXd::Zero(1);
    rp.qp.F = Eigen::MatrixXd::Zero(1, 4);
    rp.qp.F(0, 0) = -1;
    rp.qp.A = Eigen::MatrixXd::Ones(1, 1);
    rp.qp.b = Eigen::VectorXd::Constant(1, 0.5);
    rp.qp.S = Eigen::MatrixXd::Zero(1, 4);
    rp.qp.row_names = {"U<=0.5"};
    rp.F0 = Eigen::MatrixXd::Zero(1, 4);
    rp.F0(0, 1) = -1;
    rp.G0 = Eigen::MatrixXd::Constant(1, 1, 3.0);
    rp.xdot_max = 1.2;
    CHECK_THROWS_WITH(alpha_by_bracketing(rp, 0.2), Catch::Contains("decreases"));
}

TEST_CASE("alpha: modelling choices move the paper value as documented") {
    const std::vector<ModellingChoice> rows = modelling_choice_study(test::paper_crane(50), 0.5);
    REQUIRE(rows.size() == 6);
    CHECK(rows[0].alpha == Approx(paper_alpha).margin(1e-6));
    for (const ModellingChoice& r : rows) UNSCOPED_INFO(r.name << ": " << r.alpha);
    CHECK(rows[2].name == "tail hold");
    CHECK(rows[2].alpha == Approx(0.9979).margin(5e-4));
    CHECK(rows[3].alpha == Approx(0.7802).margin(5e-4));  // no 1/2: far off, so the 1/2 of (12) is meant
    CHECK(std::abs(rows[4].alpha - rows[0].alpha) < 1e-3);  // A(2,4) erratum: small
}
