// runtime_c/empcc_pwa.h's lattice evaluator (EMPCC_LATTICE) on hand-made tables: the max over
// the terms of the min over each term's laws, the feasible set's facets, the force limits, the
// mirror, and corrupted tables refused (BAD_TABLE, u_safe) rather than read out of bounds.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <vector>

#define EMPCC_REAL double
#define EMPCC_INDEX std::uint16_t
#define EMPCC_N_THETA 1
#define EMPCC_LATTICE 3
#include "empcc_pwa.h"

namespace {

// theta in [-4, 4]; laws (u = u_c + K0 (theta - c)): l0 = theta, l1 = 2 - theta, l2 = 0.5;
// terms {l0, l1} and {l2}: u0 = max(min(theta, 2 - theta), 0.5); the facet theta <= 3.
const double box_lo[1] = {-4}, box_hi[1] = {4};
const double planes[2] = {1, 3};
const double laws[9] = {1, 0, 0, -1, 2, 0, 0, 0.5, 0};

struct Tables {
    std::vector<std::uint16_t> terms = {0, 2, 3, 0, 1, 2};
    empcc_pwa t{};
    Tables() {
        t.box_lo = box_lo;
        t.box_hi = box_hi;
        t.planes = planes;
        t.laws = laws;
        t.n_laws = 3;
        t.terms = terms.data();
        t.n_terms = 2;
        t.n_entries = 3;
        t.n_planes = 1;
        t.u_min = -1;
        t.u_max = 1;
        t.u_safe = 0;
    }
    int eval(double theta, double& u) {
        t.terms = terms.data();
        const double x[1] = {theta};
        return empcc_pwa_eval(&t, x, &u);
    }
};

double expected(double theta) { return std::clamp(std::max(std::min(theta, 2 - theta), 0.5), -1.0, 1.0); }

}  // namespace

TEST_CASE("runtime lattice: max over terms of min over laws, on the feasible set, clamped") {
    Tables tab;
    for (double theta = -3.9; theta < 3; theta += 0.013) {
        double u = 99;
        INFO("theta = " << theta);
        REQUIRE(tab.eval(theta, u) == EMPCC_STATUS_OK);
        CHECK(u == expected(theta));
    }
    double u = 99;
    CHECK(tab.eval(3.5, u) == EMPCC_STATUS_NO_REGION);  // beyond the facet
    CHECK(u == 0);
    CHECK(tab.eval(9, u) == (EMPCC_STATUS_CLAMPED | EMPCC_STATUS_NO_REGION));
    CHECK(tab.eval(-9, u) == EMPCC_STATUS_CLAMPED);
    CHECK(u == expected(-4));
    // the mirror: the tables' half theta >= 0, u0(-theta) = -u0(theta)
    tab.t.mirror = 1;
    CHECK(tab.eval(-1.5, u) == EMPCC_STATUS_OK);
    CHECK(u == -expected(1.5));
}

TEST_CASE("runtime lattice: corrupted terms give BAD_TABLE and u_safe, never a read outside them") {
    const std::vector<std::vector<std::uint16_t>> bad = {
        {0, 3, 3, 0, 1, 2},  // an empty term (offsets not increasing)
        {0, 2, 4, 0, 1, 2},  // an offset past the entries
        {0, 2, 3, 0, 3, 2},  // a law index past the laws
        {2, 1, 3, 0, 1, 2},  // offsets decreasing
    };
    for (const auto& terms : bad) {
        Tables tab;
        tab.terms = terms;
        double u = 99;
        CHECK(tab.eval(0.7, u) == EMPCC_STATUS_BAD_TABLE);
        CHECK(u == 0);
    }
    Tables none;
    none.t.n_terms = 0;
    double u = 99;
    CHECK(none.eval(0.7, u) == EMPCC_STATUS_BAD_TABLE);
    Tables many;
    many.t.n_laws = 4;  // more laws than the stack array the runtime was compiled for
    CHECK(many.eval(0.7, u) == EMPCC_STATUS_BAD_TABLE);
    CHECK(u == 0);
}
