// The generated C controller (tests/data/crane_c5_vel10.json, generated at build time in
// float as tf_mpc, in double as td_mpc and in fixed point as tq_mpc, with a tree; as lf_mpc,
// ld_mpc and lq_mpc with a lattice) against the partition it was generated from.
#include "engine/sampled_check.hpp"
#include "reference/reference_qp.hpp"
#include "crane/crane_file.hpp"
#include "engine/mpqp.hpp"
#include "crane/qp.hpp"
#include "tools/native.hpp"

#include "ld_mpc.h"
#include "lf_mpc.h"
#include "lq_mpc.h"
#include "td_mpc.h"
#include "tf_mpc.h"
#include "tq_mpc.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

using namespace empcc;

// The status bits are defined once, in runtime_c/empcc_pwa.h: the generated headers' names and
// the C++ side's (NativeController, verify) are its values.
static_assert(TD_MPC_OK == EMPCC_STATUS_OK && TD_MPC_CLAMPED == EMPCC_STATUS_CLAMPED &&
                  TD_MPC_NO_REGION == EMPCC_STATUS_NO_REGION && TD_MPC_NONFINITE == EMPCC_STATUS_NONFINITE &&
                  TD_MPC_BAD_TABLE == EMPCC_STATUS_BAD_TABLE && TF_MPC_NO_REGION == EMPCC_STATUS_NO_REGION,
              "generated status names");
static_assert(ControllerStatus::ok == TD_MPC_OK && ControllerStatus::clamped == TD_MPC_CLAMPED &&
                  ControllerStatus::no_region == TD_MPC_NO_REGION && ControllerStatus::nonfinite == TD_MPC_NONFINITE &&
                  ControllerStatus::bad_table == TD_MPC_BAD_TABLE,
              "the C++ side's status bits");

namespace {

struct Fixture {
    CraneProblem pb = load_crane_problem(EMPCC_GEN_CONFIG);
    MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    Partition part = solve_certified(qp, reference_oracle()).partition;  // what `empcc generate` used

    double u_ref(const Eigen::VectorXd& th, int region) const {
        const CriticalRegion& r = part.regions[static_cast<std::size_t>(region)];
        return std::min(pb.limits.u_max, std::max(pb.limits.u_min, r.K0.dot(th) + r.k0));
    }
};

const Fixture& fixture() {
    static const Fixture f;
    return f;
}

// Random samples of the box, and points 1e-7 inside each facet of every region (from its
// Chebyshev centre along the facet normal, where that stays inside the region).
std::vector<std::pair<Eigen::VectorXd, int>> test_points(const Fixture& f, std::size_t& random) {
    std::vector<std::pair<Eigen::VectorXd, int>> pts;
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(0, 1);
    const ParamBox& box = f.qp.theta_box;
    for (int s = 0; s < 100000; ++s) {
        Eigen::VectorXd th(4);
        for (int i = 0; i < 4; ++i) th(i) = box.lo(i) + u(rng) * (box.hi(i) - box.lo(i));
        const int r = locate(f.part, th);
        if (r >= 0) pts.emplace_back(th, r);
    }
    random = pts.size();
    for (std::size_t r = 0; r < f.part.regions.size(); ++r) {
        const CriticalRegion& reg = f.part.regions[r];
        for (Eigen::Index i = 0; i < reg.G.rows(); ++i) {
            const double gap = reg.w(i) - reg.G.row(i).dot(reg.center);
            const Eigen::VectorXd p = reg.center + (gap - 1e-7) * reg.G.row(i).transpose();
            if (gap > 2e-7 && contains(reg, p, -1e-9)) pts.emplace_back(p, static_cast<int>(r));
        }
    }
    return pts;
}

}  // namespace

using DoubleEval = int (*)(const double*, double*);
using FloatEval = int (*)(const float*, float*);
using Q31Eval = int (*)(const std::int32_t*, std::int32_t*);

// One controller in double and float against the partition at every test point.
void check_real(DoubleEval td, FloatEval tf) {
    const Fixture& f = fixture();
    std::size_t random = 0;
    const auto pts = test_points(f, random);
    REQUIRE(pts.size() > 60000);
    const double u_max = f.pb.limits.u_max;
    double err_d = 0, err_f = 0, err_f_random = 0;
    std::size_t k = 0, worst_f = 0;
    for (const auto& [th, region] : pts) {
        ++k;
        const double ref = f.u_ref(th, region);
        const double td_theta[4] = {th(0), th(1), th(2), th(3)};
        double ud = 0;
        INFO("theta = " << th.transpose() << ", region " << region);
        REQUIRE(td(td_theta, &ud) == EMPCC_STATUS_OK);
        err_d = std::max(err_d, std::abs(ud - ref));
        const float tf_theta[4] = {static_cast<float>(th(0)), static_cast<float>(th(1)), static_cast<float>(th(2)),
                                   static_cast<float>(th(3))};
        float uf = 0;
        const int sf = tf(tf_theta, &uf);
        CHECK((sf == EMPCC_STATUS_OK || sf == EMPCC_STATUS_CLAMPED));  // float rounding may step out of the box by an ulp
        const double ef = std::abs(static_cast<double>(uf) - ref);
        if (ef > err_f) worst_f = k - 1;
        err_f = std::max(err_f, ef);
        if (k <= random) err_f_random = std::max(err_f_random, ef);
    }
    // double: the tables hold the laws to the last bit; a point served by a neighbour's law
    // (parts thinner than the tree's keep_radius) would differ by far more; a lattice's terms are
    // certified within verify's double tolerance, 1e-6 u_max (measured: 4e-5 N of 150). float:
    // theta and the tables rounded to 24 bits, |K0| up to ~1e4 N per unit: ~1e-3 N at worst.
    CHECK(err_d <= 1e-6 * u_max);
    CHECK(err_f <= 1e-4 * u_max);
    WARN("max |u0 - u0_partition|: double " << err_d << " N, float " << err_f << " N (random samples " << err_f_random
                                            << " N) over " << pts.size() << " points; float worst at "
                                            << pts[worst_f].first.transpose() << " region " << pts[worst_f].second);
}

TEST_CASE("generated C (double) gives the partition's first move to 1e-9 of u_max, float to 1e-4") {
    check_real(td_mpc_eval, tf_mpc_eval);
    // the tree's double tables: exactly the laws (the bound above is the lattice's)
    const Fixture& f = fixture();
    std::size_t random = 0;
    double err = 0;
    for (const auto& [th, region] : test_points(f, random)) {
        const double x[4] = {th(0), th(1), th(2), th(3)};
        double u = 0;
        REQUIRE(td_mpc_eval(x, &u) == TD_MPC_OK);
        err = std::max(err, std::abs(u - f.u_ref(th, region)));
    }
    CHECK(err <= 1e-9 * f.pb.limits.u_max);
}

TEST_CASE("generated C as a lattice (double, float) gives the partition's first move as the tree does") {
    check_real(ld_mpc_eval, lf_mpc_eval);
}

// A q31 controller: frac its theta formats, the header's law bound, u0's format.
void check_q31(Q31Eval tq, const int frac[4], double law_error, int u_frac) {
    const Fixture& f = fixture();
    std::size_t random = 0;
    const auto pts = test_points(f, random);
    const double u_max = f.pb.limits.u_max;
    // the bound holds where the tree serves theta's own law; thin parts of a cell (thinner than
    // keep_radius) get a neighbour's law within thin_float u_max, as in float
    const double tol = law_error + 1e-4 * u_max;
    double err = 0;
    std::size_t compared = 0;
    for (const auto& [th, region] : pts) {
        std::int32_t x[4];
        Eigen::VectorXd at(4);
        for (int i = 0; i < 4; ++i) {
            x[i] = static_cast<std::int32_t>(std::lround(std::ldexp(th(i), frac[i])));
            at(i) = std::ldexp(static_cast<double>(x[i]), -frac[i]);
        }
        // the region of the theta received (rounding moves it by ~1e-9: mostly the same one)
        const int r = contains(f.part.regions[static_cast<std::size_t>(region)], at, 0) ? region : locate(f.part, at);
        if (r < 0) continue;
        std::int32_t y = 0;
        INFO("theta = " << at.transpose() << ", region " << r);
        REQUIRE(tq(x, &y) == EMPCC_STATUS_OK);
        err = std::max(err, std::abs(std::ldexp(static_cast<double>(y), -u_frac) - f.u_ref(at, r)));
        ++compared;
    }
    CHECK(compared > 60000);
    CHECK(law_error < 1e-3 * u_max);
    CHECK(err <= tol);
    WARN("q31: max |u0 - u0_partition| " << err << " N over " << compared << " points; the header's law bound "
                                         << law_error << " N");
}

TEST_CASE("generated C (q31) gives the partition's first move within the header's bound at the theta it receives") {
    const int frac[4] = {TQ_MPC_THETA_FRAC_BITS_LIST};
    check_q31(tq_mpc_eval, frac, TQ_MPC_Q31_LAW_ERROR, TQ_MPC_U_FRAC_BITS);
}

TEST_CASE("generated C as a lattice (q31): within the header's bound at the theta it receives") {
    const int frac[4] = {LQ_MPC_THETA_FRAC_BITS_LIST};
    check_q31(lq_mpc_eval, frac, LQ_MPC_Q31_LAW_ERROR, LQ_MPC_U_FRAC_BITS);
}

// Out-of-box, NaN and Inf theta: the documented status and a bounded u0.
void check_bad_input(DoubleEval td, FloatEval tf) {
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    const double u_min = TD_MPC_U_MIN, u_max = TD_MPC_U_MAX;
    double u = 1234;
    const double far[4] = {5, -2, 9, 3};
    CHECK((td(far, &u) & EMPCC_STATUS_CLAMPED) != 0);
    CHECK((u >= u_min && u <= u_max));
    // Clamped input equals the evaluation at the clamped point.
    const double at_corner[4] = {1.2, -0.3, 1, 1.2};
    double u_corner = 0;
    const int s_corner = td(at_corner, &u_corner);
    CHECK((s_corner & EMPCC_STATUS_CLAMPED) == 0);
    if ((s_corner & EMPCC_STATUS_NO_REGION) == 0) CHECK(u == u_corner);
    for (const double bad : {nan, inf, -inf}) {
        const double th[4] = {0.1, bad, 0, 0.5};
        u = 1234;
        CHECK(td(th, &u) == EMPCC_STATUS_NONFINITE);
        CHECK(u == TD_MPC_U_SAFE);
        const float thf[4] = {0.1f, static_cast<float>(bad), 0, 0.5f};
        float uf = 1234;
        CHECK(tf(thf, &uf) == EMPCC_STATUS_NONFINITE);
        CHECK(uf == TF_MPC_U_SAFE);
    }
    CHECK((TD_MPC_U_SAFE >= u_min && TD_MPC_U_SAFE <= u_max));
    // A sweep over and beyond the box: u0 always within the force limits, status defined.
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> g(-3, 3);
    for (int s = 0; s < 20000; ++s) {
        const double th[4] = {g(rng), g(rng), g(rng), g(rng)};
        u = nan;
        const int st = td(th, &u);
        CHECK((st & ~(EMPCC_STATUS_CLAMPED | EMPCC_STATUS_NO_REGION)) == 0);
        CHECK((u >= u_min && u <= u_max));
    }
}

TEST_CASE("generated C: out-of-box, NaN and Inf give the documented status and a bounded u0") {
    static_assert(TD_MPC_U_SAFE == LD_MPC_U_SAFE && TF_MPC_U_SAFE == LF_MPC_U_SAFE, "one crane");
    check_bad_input(td_mpc_eval, tf_mpc_eval);
    check_bad_input(ld_mpc_eval, lf_mpc_eval);
}

// u0(-theta) = -u0(theta) bit for bit (negation is exact).
void check_mirror(DoubleEval td, FloatEval tf) {
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> u(-1.3, 1.3);
    int no_region = 0;
    for (int s = 0; s < 20000; ++s) {
        const double th[4] = {u(rng), 0.3 * u(rng), u(rng), u(rng)}, mth[4] = {-th[0], -th[1], -th[2], -th[3]};
        double a = 0, b = 0;
        const int sa = td(th, &a), sb = td(mth, &b);
        INFO("theta = " << th[0] << ", " << th[1] << ", " << th[2] << ", " << th[3]);
        CHECK(sa == sb);
        no_region += (sa & EMPCC_STATUS_NO_REGION) != 0;
        if ((sa & EMPCC_STATUS_NO_REGION) == 0) CHECK(a == -b);  // bit for bit: negation is exact
        const float tf_[4] = {static_cast<float>(th[0]), static_cast<float>(th[1]), static_cast<float>(th[2]),
                              static_cast<float>(th[3])};
        const float mtf[4] = {-tf_[0], -tf_[1], -tf_[2], -tf_[3]};
        float fa = 0, fb = 0;
        CHECK(tf(tf_, &fa) == tf(mtf, &fb));
        if ((sa & EMPCC_STATUS_NO_REGION) == 0) CHECK(fa == -fb);
    }
    CHECK(no_region < 20000);
}

TEST_CASE("generated C: the odd crane's tables are half, and the mirrored half is exact") {
    // generate detected the symmetry (the header says which half the tables cover); the
    // generated-C tests above check the whole box against the partition.
    for (const char* name : {"/generated_tf/tf_mpc.h", "/generated_lf/lf_mpc.h"}) {
        std::ifstream in(std::string(EMPCC_GENERATED_DIR) + name);
        const std::string header(std::istreambuf_iterator<char>(in), {});
        CHECK(header.find("Symmetry: the problem is odd, u0(-theta) = -u0(theta)") != std::string::npos);  // the prose
    }
    CHECK(TF_MPC_MIRROR == 1);  // the fact: theta[0] >= 0 is covered
    CHECK(LF_MPC_MIRROR == 1);
    check_mirror(td_mpc_eval, tf_mpc_eval);
    check_mirror(ld_mpc_eval, lf_mpc_eval);
}
