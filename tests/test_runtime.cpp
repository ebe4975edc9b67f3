// runtime_c/empcc_pwa.h on its own, and what the float tables must hold for it: the plane test
// against the generator's double planes (float rounding alone puts theta on the wrong side),
// and the laws' u_c at their float-rounded centres.
#include "emit/emit.hpp"
#include "lookup/merge.hpp"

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

TEST_CASE("emit: a float law's u_c is the law at its centre as stored (rounded to float)") {
    // |K0| = 7e6 as in the slivers of c = 5; c = (1.1, 0.3) is 2.4e-8 from its float in the
    // first entry, which the law turns into 0.17 N.
    FirstMovePartition fm;
    fm.box.lo = Eigen::Vector2d(-2, -2);
    fm.box.hi = Eigen::Vector2d(2, 2);
    const Eigen::Vector2d c(1.1, 0.3);
    fm.laws.push_back({Eigen::RowVector2d(7e6, 0), 100 - 7e6 * 1.1, c});
    PointLocationTree tree;
    tree.laws = 1;
    tree.root = PointLocationTree::leaf_code(0);
    ControllerInfo info;
    info.parameters = {"x", "y"};
    info.box = fm.box;
    info.Ts = 0.01;
    info.u_min = -150;
    info.u_max = 150;
    info.input_name = "test";
    info.input_hash = "0";
    EmitOptions eo;
    eo.prefix = "t";
    std::string text;
    for (const GeneratedFile& f : emit_controller(tree, fm, info, eo))
        if (f.name == "t_mpc.c") text = f.text;
    const std::size_t at = text.find("t_laws[");
    REQUIRE(at != std::string::npos);
    const std::size_t open = text.find('{', at), close = text.find('}', open);
    std::vector<double> row;  // K0 (2), u_c, c (2)
    std::string entries = text.substr(open + 1, close - open - 1);
    for (std::size_t p = 0; p < entries.size();) {
        std::size_t used = 0;
        row.push_back(static_cast<double>(std::stof(entries.substr(p), &used)));  // float literals
        p = entries.find(',', p + used);
        if (p == std::string::npos) break;
        ++p;
    }
    REQUIRE(row.size() == 5);
    const Eigen::Vector2d stored_c(row[3], row[4]);
    CHECK(stored_c == c.cast<float>().cast<double>());
    CHECK(std::abs(fm.laws[0].at(stored_c) - row[2]) <= 1e-5);  // u_c ~ 100 rounded to float: 4e-6
    CHECK(std::abs(fm.laws[0].at(c) - row[2]) > 0.1);               // what the unrounded centre gives
}
