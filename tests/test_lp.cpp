// The engine's LPs: the dense dual simplex against CGAL's exact LP on random, degenerate and
// infeasible problems, and the rigorous upper bound of the facets' screen.
#include "numerics/lp.hpp"
#include "numerics/polytope.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace empcc;

namespace {

// m random unit rows at distance (0.2, 1.2) from the origin, in d variables bounded by +-2.
struct RandomLp {
    Eigen::MatrixXd G;
    Eigen::VectorXd w, c;
    lp::Bounds bounds;
    std::vector<int> rows;
};

RandomLp random_lp(std::mt19937_64& rng, int d, int m) {
    std::normal_distribution<double> n(0, 1);
    std::uniform_real_distribution<double> u(0.2, 1.2);
    RandomLp p;
    p.G.resize(m, d);
    p.w.resize(m);
    for (int i = 0; i < m; ++i) {
        for (int j = 0; j < d; ++j) p.G(i, j) = n(rng);
        p.G.row(i).normalize();
        p.w(i) = u(rng);
    }
    p.c.resize(d);
    for (int j = 0; j < d; ++j) p.c(j) = n(rng);
    p.bounds = {Eigen::VectorXd::Constant(d, -2), Eigen::VectorXd::Constant(d, 2)};
    p.rows = poly::all_rows(m);
    return p;
}

}  // namespace

TEST_CASE("dense dual simplex: the exact LP's optimum on random LPs, also with every row three times") {
    std::mt19937_64 rng(11);
    int solved = 0, total = 0;
    for (int trial = 0; trial < 300; ++trial) {
        const int d = 2 + trial % 6, m = 5 + (trial * 37) % 200;
        RandomLp p = random_lp(rng, d, m);
        if (trial % 3 == 0) {  // degenerate: each row three times (rows tie in every ratio test)
            Eigen::MatrixXd G(3 * m, d);
            Eigen::VectorXd w(3 * m);
            G << p.G, p.G, p.G;
            w << p.w, p.w, p.w;
            p.G = G;
            p.w = w;
            p.rows = poly::all_rows(3 * m);
        }
        Eigen::VectorXd x, y;
        lp::Basis basis;
        ++total;
        const lp::Result exact = lp::maximize_exact(p.G, p.w, p.rows, p.c, p.bounds);
        REQUIRE(exact.status == lp::Status::Optimal);  // the origin is feasible, the bounds finite
        if (!lp::dense_optimum(p.G, p.w, p.rows, p.c, p.bounds, x, y, basis)) continue;  // GLPK's turn
        ++solved;
        INFO("trial " << trial << ", d = " << d << ", rows " << p.rows.size());
        // The data are O(1): 1e-9 is the engine's acceptance of an LP value (lp_accuracy).
        CHECK(std::abs(p.c.dot(x) - exact.value) <= 1e-9 * (1 + std::abs(exact.value)));
        CHECK((p.G * x - p.w).maxCoeff() <= 1e-9);
        CHECK(static_cast<int>(basis.rows.size() + basis.at_lower.size() + basis.at_upper.size()) == d);
        CHECK(y.minCoeff() >= 0);
        // The answer through the engine's entry point is validated and agrees too.
        const lp::Result r = lp::maximize(p.G, p.w, p.rows, p.c, p.bounds);
        CHECK(std::abs(r.value - exact.value) <= 1e-9 * (1 + std::abs(exact.value)));
    }
    WARN("dense dual simplex solved " << solved << " of " << total << " random LPs");
    CHECK(solved * 10 >= total * 9);  // it is the fast path: GLPK only for the rest
}

TEST_CASE("dense dual simplex: many rows through the optimal vertex, and infeasible rows") {
    // A pyramid: 40 rows through the apex (0, 0, 1) of the objective x3; the vertex is
    // degenerate (40 rows active, 3 needed) and every ratio test ties.
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0, 1);
    const int m = 40;
    Eigen::MatrixXd G(m, 3);
    Eigen::VectorXd w(m);
    for (int i = 0; i < m; ++i) {
        const double a = n(rng), b = n(rng);
        G.row(i) << a, b, 1;  // a x1 + b x2 + x3 <= 1 passes through (0, 0, 1)
        w(i) = 1;
        const double norm = G.row(i).norm();
        G.row(i) /= norm;
        w(i) /= norm;
    }
    const lp::Bounds bounds{Eigen::VectorXd::Constant(3, -5), Eigen::VectorXd::Constant(3, 5)};
    const Eigen::VectorXd c = Eigen::Vector3d(0, 0, 1);
    Eigen::VectorXd x, y;
    lp::Basis basis;
    if (lp::dense_optimum(G, w, poly::all_rows(m), c, bounds, x, y, basis)) CHECK(std::abs(x(2) - 1) < 1e-12);
    const lp::Result r = lp::maximize(G, w, poly::all_rows(m), c, bounds);
    REQUIRE(r.status == lp::Status::Optimal);
    CHECK(std::abs(r.value - 1) < 1e-12);

    // x1 <= -1 and -x1 <= -1: no point; the dense simplex gives way, the LP says infeasible.
    Eigen::MatrixXd Gi(2, 2);
    Gi << 1, 0, -1, 0;
    const Eigen::VectorXd wi = Eigen::Vector2d(-1, -1);
    const lp::Bounds bi{Eigen::VectorXd::Constant(2, -3), Eigen::VectorXd::Constant(2, 3)};
    CHECK_FALSE(lp::dense_optimum(Gi, wi, {0, 1}, Eigen::Vector2d(1, 1), bi, x, y, basis));
    CHECK(lp::maximize(Gi, wi, {0, 1}, Eigen::Vector2d(1, 1), bi).status == lp::Status::Infeasible);
    // Its upper bound is still rigorous: the bounds alone (3 + 3).
    CHECK(lp::upper_bound(Gi, wi, {0, 1}, Eigen::Vector2d(1, 1), bi) >= 6);
}

TEST_CASE("upper bound: never below the exact optimum, and tight on well-conditioned LPs") {
    std::mt19937_64 rng(3);
    for (int trial = 0; trial < 100; ++trial) {
        const RandomLp p = random_lp(rng, 2 + trial % 5, 10 + trial);
        const lp::Result exact = lp::maximize_exact(p.G, p.w, p.rows, p.c, p.bounds);
        REQUIRE(exact.status == lp::Status::Optimal);
        const double ub = lp::upper_bound(p.G, p.w, p.rows, p.c, p.bounds);
        CHECK(ub >= exact.value);
        CHECK(ub <= exact.value + 1e-9 * (1 + std::abs(exact.value)));
    }
}
