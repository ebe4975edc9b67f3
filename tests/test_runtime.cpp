// runtime_c/empcc_pwa.h on its own: the plane test of float tables, against the generator's
// double planes, where float rounding alone would put theta on the wrong side.
#include "empcc/emit.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <random>

#define EMPCC_REAL float
#define EMPCC_INDEX std::uint16_t
#define EMPCC_N_THETA 4
#include "empcc_pwa.h"

using namespace empcc;

TEST_CASE("runtime: float plane tests near a plane take the side of the double plane") {
    // Random unit planes through the box [-1.2, 1.2]^4 and float points 1e-10 .. 1e-4 from them
    // (float resolution there: ~1e-7). Reference: the double plane in double arithmetic, on
    // points more than 1e-12 from it (double's own resolution is ~1e-15).
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> unit(-1, 1), decade(-10, -4);
    const int planes = 200, points = 500;
    std::vector<Hyperplane> hs;
    std::vector<float> rows, residues;
    ParamBox box;
    box.lo = Eigen::VectorXd::Constant(4, -1.2);
    box.hi = Eigen::VectorXd::Constant(4, 1.2);
    for (int p = 0; p < planes; ++p) {
        Hyperplane h{Eigen::RowVectorXd(4), 0};
        for (int i = 0; i < 4; ++i) h.a(i) = unit(rng);
        h.a.normalize();
        Eigen::VectorXd x(4);
        for (int i = 0; i < 4; ++i) x(i) = 1.2 * unit(rng);
        h.b = h.a.dot(x);
        hs.push_back(h);
        for (int j = 0; j <= 4; ++j) {
            const double v = j < 4 ? h.a(j) : h.b;
            rows.push_back(static_cast<float>(v));
            residues.push_back(static_cast<float>(v - static_cast<double>(static_cast<float>(v))));
        }
    }
    const float tol = static_cast<float>(float_test_tolerance(hs, box));
    CHECK(tol < 1e-5f);
    // One node on plane p, its leaves laws u0 = -1 (below) and +1 (above).
    const float lo[4] = {-1.2f, -1.2f, -1.2f, -1.2f}, hi[4] = {1.2f, 1.2f, 1.2f, 1.2f};
    const float laws[18] = {0, 0, 0, 0, -1, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0};
    std::uint16_t node_plane[1] = {0};
    const std::uint16_t node_child[2] = {1, 2};
    empcc_pwa t{};
    t.box_lo = lo;
    t.box_hi = hi;
    t.planes = rows.data();
    t.node_plane = node_plane;
    t.node_child = node_child;
    t.laws = laws;
    t.n_nodes = 1;
    t.n_laws = 2;
    t.depth = 1;
    t.u_min = -2;
    t.u_max = 2;
    t.plane_tol = tol;
    const auto below = [&](const float theta[4]) {
        float u = 0;
        REQUIRE(empcc_pwa_eval(&t, theta, &u) == EMPCC_STATUS_OK);
        return u < 0;
    };
    std::size_t compared = 0, float_only_wrong = 0, wrong = 0;
    for (int p = 0; p < planes; ++p)
        for (int k = 0; k < points; ++k) {
            const Hyperplane& h = hs[static_cast<std::size_t>(p)];
            Eigen::VectorXd x(4);
            for (int i = 0; i < 4; ++i) x(i) = 1.2 * unit(rng);
            x += (h.b - h.a.dot(x)) * h.a.transpose();  // onto the plane, then off it
            x += (k % 2 ? 1 : -1) * std::pow(10.0, decade(rng)) * h.a.transpose();
            float theta[4];
            Eigen::VectorXd xf(4);
            for (int i = 0; i < 4; ++i) xf(i) = theta[i] = static_cast<float>(x(i));
            if ((xf.array().abs() > 1.2).any()) continue;
            const double s = h.a.dot(xf) - h.b;
            if (std::abs(s) <= 1e-12) continue;
            ++compared;
            node_plane[0] = static_cast<std::uint16_t>(p);
            t.plane_residues = residues.data();
            wrong += below(theta) != (s <= 0);
            t.plane_residues = nullptr;  // the float test alone
            float_only_wrong += below(theta) != (s <= 0);
        }
    INFO(compared << " points compared");
    CHECK(compared > 50000);
    CHECK(wrong == 0);
    CHECK(float_only_wrong > 1000);  // what the residues are for
}
