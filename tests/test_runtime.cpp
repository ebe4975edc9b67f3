// runtime_c/empcc_pwa.h on its own, and what the generated files must hold for it: the plane test
// against the generator's double planes (float rounding alone puts theta on the wrong side),
// the laws' u_c at their float-rounded centres, and the header's statements (status bits,
// tolerances, what bit-exactness needs, the stack).
#include "emit/emit.hpp"
#include "emit/render.hpp"
#include "lookup/merge.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <random>

#define EMPCC_REAL float
#define EMPCC_Q31 1
#define EMPCC_INDEX std::uint16_t
#define EMPCC_N_THETA 4
#include "empcc_pwa.h"

using namespace empcc;

TEST_CASE("runtime: float plane tests near a plane take the side of the double plane") {
    // Random unit planes through the box [-1.2, 1.2]^4 and float points 1e-10 .. 1e-4 from them
    // (float resolution there: ~1e-7). Reference: the double plane in double arithmetic, on
    // points further from it than the 16-bit residues' quantisation (residues.error) + 1e-12
    // (double's own resolution is ~1e-15).
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> unit(-1, 1), decade(-10, -4);
    const int planes = 200, points = 500;
    std::vector<Hyperplane> hs;
    std::vector<float> rows;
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
        }
    }
    const float tol = static_cast<float>(float_test_tolerance(hs, box));
    CHECK(tol < 1e-5f);
    const PlaneResidues residues = plane_residues(hs, box);
    CHECK(residues.error < 1e-11);
    // One node on plane p, its leaves laws u0 = -1 (below) and +1 (above).
    const float lo[4] = {-1.2f, -1.2f, -1.2f, -1.2f}, hi[4] = {1.2f, 1.2f, 1.2f, 1.2f};
    const float laws[18] = {0, 0, 0, 0, -1, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0};
    // one node of two leaves, law 0 below and law 1 above (packed in the second entry)
    std::uint16_t tree[4] = {EMPCC_NODE_LEAVES, 0 | 1 << 8, 0, 0};  // + the 2 entries of padding
    empcc_pwa t{};
    t.box_lo = lo;
    t.box_hi = hi;
    t.planes = rows.data();
    t.tree = tree;
    t.laws = laws;
    t.n_tree = 2;
    t.n_laws = 2;
    t.depth = 1;
    t.u_min = -2;
    t.u_max = 2;
    t.plane_tol = tol;
    t.plane_err = float_test_factor(4);
    t.residue_scale = static_cast<float>(residues.scale);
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
            if (std::abs(s) <= residues.error + 1e-12) continue;  // within the residues' quantisation
            ++compared;
            tree[0] = static_cast<std::uint16_t>(p << 2 | EMPCC_NODE_LEAVES);
            t.plane_residues = residues.q.data();
            wrong += below(theta) != (s <= 0);
            t.plane_residues = nullptr;  // the float test alone
            float_only_wrong += below(theta) != (s <= 0);
        }
    INFO(compared << " points compared");
    CHECK(compared > 50000);
    CHECK(wrong == 0);
    CHECK(float_only_wrong > 1000);  // what the residues are for
}

TEST_CASE("runtime: q31 plane tests take the side of the double plane beyond the stated error, overflow-free") {
    // Random unit planes through the box (one coordinate's range 1e3 times another's, so the
    // formats differ) and points on the q31 grid 1e-13 .. 1e-4 from them; the reference is the
    // double plane at the grid point in long double (64-bit significand: the products of 53-
    // and 30-bit numbers to ~1e-19), on points further from it than FixedPlanes::error.
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> unit(-1, 1), decade(-13, -4);
    ParamBox box;
    box.lo = Eigen::Vector4d(-1.2, -0.003, -40, -1);
    box.hi = -box.lo;
    const FixedFormat ff = fixed_format(box, 150);
    std::vector<Hyperplane> hs;
    for (int p = 0; p < 200; ++p) {
        Hyperplane h{Eigen::RowVectorXd(4), 0};
        for (int i = 0; i < 4; ++i) h.a(i) = unit(rng) / (box.hi(i));  // every coordinate matters
        h.a.normalize();
        Eigen::VectorXd x(4);
        for (int i = 0; i < 4; ++i) x(i) = box.hi(i) * unit(rng);
        h.b = h.a.dot(x);
        hs.push_back(h);
    }
    const FixedPlanes fp = fixed_planes(hs, box, ff);
    REQUIRE(fp.a.size() == 200 * 8);
    CHECK(fp.error < 1e-12);
    std::int32_t lo[4], hi[4];
    for (int i = 0; i < 4; ++i) {
        hi[i] =
            static_cast<std::int32_t>(std::floor(std::ldexp(box.hi(i), ff.theta_frac[static_cast<std::size_t>(i)])));
        lo[i] = -hi[i];
        CHECK(hi[i] < (1 << 29));
        CHECK(hi[i] >= (1 << 28));  // the format uses the bits it has
    }
    // one node of two leaves: law 0 (y = -1000) below, law 1 (+1000) above
    const std::int32_t laws[20] = {0, 0, 0, 0, 0, 0, 0, 0, -1000, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1000, 0};
    std::uint16_t tree[4] = {EMPCC_NODE_LEAVES, 0 | 1 << 8, 0, 0};
    empcc_pwa_q31 t{};
    t.box_lo = lo;
    t.box_hi = hi;
    t.planes = fp.a.data();
    t.plane_b = fp.b.data();
    t.plane_residues = fp.residues.data();
    t.tree = tree;
    t.laws = laws;
    t.n_tree = 2;
    t.n_laws = 2;
    t.depth = 1;
    t.u_min = -2000;
    t.u_max = 2000;
    std::size_t compared = 0, close = 0, wrong = 0;
    for (int p = 0; p < 200; ++p)
        for (int k = 0; k < 500; ++k) {
            const Hyperplane& h = hs[static_cast<std::size_t>(p)];
            Eigen::VectorXd x(4);
            for (int i = 0; i < 4; ++i) x(i) = box.hi(i) * unit(rng);
            x += (h.b - h.a.dot(x)) * h.a.transpose();
            x += (k % 2 ? 1 : -1) * std::pow(10.0, decade(rng)) * h.a.transpose();
            std::int32_t q[4];
            long double s = -static_cast<long double>(h.b);
            bool inside = true;
            for (int i = 0; i < 4; ++i) {
                const int f = ff.theta_frac[static_cast<std::size_t>(i)];
                q[i] = static_cast<std::int32_t>(std::lround(std::ldexp(x(i), f)));
                inside = inside && q[i] >= lo[i] && q[i] <= hi[i];
                s += static_cast<long double>(h.a(i)) * std::ldexp(static_cast<long double>(q[i]), -f);
            }
            if (!inside || std::abs(static_cast<double>(s)) <= fp.error + 1e-15) continue;
            ++compared;
            close += std::abs(static_cast<double>(s)) < 1e-8;  // within the first stage's bound: the second decides
            tree[0] = static_cast<std::uint16_t>(p << 2 | EMPCC_NODE_LEAVES);
            std::int32_t y = 0;
            REQUIRE(empcc_pwa_q31_eval(&t, q, &y) == EMPCC_STATUS_OK);
            wrong += (y < 0) != (s <= 0);
        }
    INFO(compared << " points compared, " << close << " within 1e-8 of their plane");
    CHECK(compared > 30000);
    CHECK(close > 10000);
    CHECK(wrong == 0);
    // the extremes of int32_t are clamped into the box, without overflow (UBSan in the fuzz build)
    const std::int32_t extreme[4] = {INT32_MIN, INT32_MAX, INT32_MIN, INT32_MAX};
    std::int32_t y = 0;
    CHECK(empcc_pwa_q31_eval(&t, extreme, &y) == EMPCC_STATUS_CLAMPED);
    CHECK(std::abs(y) == 1000);
}

TEST_CASE("emit: 16-bit plane residues: one power of two, the largest filling 15 bits, each within half of it") {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(-1, 1);
    std::vector<Hyperplane> hs;
    for (int p = 0; p < 50; ++p) {
        Hyperplane h{Eigen::RowVectorXd(3), 2.5 * unit(rng)};
        for (int i = 0; i < 3; ++i) h.a(i) = unit(rng);
        h.a.normalize();
        hs.push_back(h);
    }
    ParamBox box;
    box.lo = Eigen::Vector3d(-1, -2, -3);
    box.hi = Eigen::Vector3d(1, 2, 3);
    const PlaneResidues r = plane_residues(hs, box);
    int e = 0;
    CHECK(std::frexp(r.scale, &e) == 0.5);  // a power of two
    REQUIRE(r.q.size() == 50 * 4);
    int largest = 0;
    for (std::size_t k = 0; k < r.q.size(); ++k) {
        const Hyperplane& h = hs[k / 4];
        const double x = k % 4 < 3 ? h.a(static_cast<Eigen::Index>(k % 4)) : h.b;
        const double residue = x - static_cast<double>(static_cast<float>(x));
        CHECK(std::abs(r.q[k] * r.scale - residue) <= r.scale / 2);
        largest = std::max(largest, std::abs(static_cast<int>(r.q[k])));
    }
    CHECK(largest <= 32767);
    CHECK(largest > 16383);  // the next smaller scale would overflow 16 bits
    CHECK(r.error == r.scale / 2 * (1 + 2 + 3 + 1));
    CHECK(r.error < 1e-10);
}

TEST_CASE("runtime: the error-free float transformations are exact") {
    // Products of floats are exact in double (48 bits), and so are their sums here (operands
    // within 2^20 of each other: at most 44 bits), so double is the reference. Random
    // significands over 20 binary orders, signs mixed, and the halves of Veltkamp's split.
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> mant(1, 2), expo(-10, 10);
    const auto draw = [&] {
        const double m = mant(rng) * std::exp2(std::floor(expo(rng)));
        return static_cast<float>(rng() % 2 ? m : -m);
    };
    int inexact_products = 0;
    for (int k = 0; k < 100000; ++k) {
        const float a = draw(), b = draw();
        float e = 0;
        const float p = empcc_two_prod(a, b, &e);
        REQUIRE(static_cast<double>(p) + static_cast<double>(e) == static_cast<double>(a) * static_cast<double>(b));
        inexact_products += e != 0;
        const float s = empcc_two_sum(a, b, &e);
        REQUIRE(static_cast<double>(s) + static_cast<double>(e) == static_cast<double>(a) + static_cast<double>(b));
        float hi = 0, lo = 0;
        empcc_split(a, &hi, &lo);
        REQUIRE(hi + lo == a);
        // at most 12 significant bits each: their product with any 12-bit number is exact
        REQUIRE(static_cast<float>(hi * 4095.0f) == static_cast<double>(hi) * 4095.0);
        REQUIRE(static_cast<float>(lo * 4095.0f) == static_cast<double>(lo) * 4095.0);
    }
    CHECK(inexact_products > 90000);  // the error terms carry what float rounding drops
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
    CHECK(std::abs(fm.laws[0].at(c) - row[2]) > 0.1);  // what the unrounded centre gives
}

namespace {

// The files of a controller with one law over the box [-1, 1]^d (a tree that is one leaf).
std::vector<GeneratedFile> one_law_controller(int d, bool real_double, const std::string& tolerances,
                                              const DocParagraph& reference = {}) {
    FirstMovePartition fm;
    fm.box.lo = Eigen::VectorXd::Constant(d, -1);
    fm.box.hi = Eigen::VectorXd::Constant(d, 1);
    fm.laws.push_back({Eigen::RowVectorXd::Zero(d), 1, Eigen::VectorXd::Zero(d)});
    PointLocationTree tree;
    tree.laws = 1;
    tree.root = PointLocationTree::leaf_code(0);
    ControllerInfo info;
    info.parameters.assign(static_cast<std::size_t>(d), "x");
    info.box = fm.box;
    info.u_min = -2;
    info.u_max = 2;
    info.input_name = "test";
    info.input_hash = "0";
    info.tolerances = tolerances;
    info.reference_doc = reference;
    EmitOptions eo;
    eo.prefix = "t";
    eo.real = real_double ? Real::Double : Real::Float;
    return emit_controller(tree, fm, info, eo);
}

std::string file_text(const std::vector<GeneratedFile>& files, const std::string& name) {
    for (const GeneratedFile& f : files)
        if (f.name == name) return f.text;
    return "";
}

}  // namespace

TEST_CASE("emit: the header names the runtime's status bits, states the tolerances and the stack") {
    const std::string tol = " *   agree = 1e-08";
    const std::string h4 = file_text(one_law_controller(4, false, tol), "t_mpc.h");
    CHECK_THAT(h4, Catch::Contains("#define T_MPC_NO_REGION EMPCC_STATUS_NO_REGION"));
    CHECK_THAT(h4, Catch::Contains("Tolerances of the generation"));
    CHECK_THAT(h4, Catch::Contains("\n" + tol + "\n"));
    CHECK_THAT(h4, Catch::Contains("-ffp-contract=off"));
    CHECK_THAT(h4, Catch::Contains("links no soft double"));
    // Float tables with 4 parameters are what the firmware tests measure: figures per target.
    CHECK_THAT(h4, Catch::Contains("#define T_MPC_STACK_BYTES_CORTEX_M4F "));
    CHECK_THAT(h4, Catch::Contains("#define T_MPC_STACK_BYTES_CORTEX_M0PLUS "));
    const std::string c4 = file_text(one_law_controller(4, false, tol), "t_mpc.c");
    CHECK_THAT(c4, Catch::Contains("EMPCC_STATUS_NO_REGION == " + std::to_string(EMPCC_STATUS_NO_REGION)));
    CHECK_THAT(c4, Catch::Contains(".plane_residues = t_plane_residues,"));
    // Other tables: no figures claimed; double tables have no near-plane fallback.
    const std::string h2 = file_text(one_law_controller(2, true, tol), "t_mpc.h");
    CHECK_THAT(h2, Catch::Contains("Not measured for double tables with 2 parameters"));
    CHECK_THAT(h2, !Catch::Contains("STACK_BYTES_CORTEX"));
    CHECK_THAT(h2, !Catch::Contains("empcc_below_exactly"));
    CHECK_THAT(file_text(one_law_controller(2, true, tol), "CMakeLists.txt"), Catch::Contains("-ffp-contract=off"));
}

TEST_CASE("emit: a caller's paragraph is its template with its values and the header's; a header key is refused") {
    const DocParagraph jog("reference_jog",
                           {{"ALPHA", "0.5"}, {"DX_MAX", "0.4"}, {"ALPHA_MAP", " *   map"}, {"ALPHA_WARNING", ""}});
    const std::string h = file_text(one_law_controller(2, false, "", jog), "t_mpc.h");
    CHECK_THAT(h, Catch::Contains("\n * Jog reference: w1 = T_MPC_ALPHA while"));  // GUARD: the header's
    CHECK_THAT(h, Catch::Contains("alpha = 0.5 m/s keeps the predicted stopping overshoot\n * at dx_max = 0.4 m."));
    CHECK_THAT(h, Catch::Contains("interpolate this map:\n *   map\n"));
    CHECK_THROWS_AS(one_law_controller(2, false, "", DocParagraph("reference_mpqp", {{"GUARD", "X"}})),
                    std::logic_error);
}

TEST_CASE("emit: wrap_comment rewraps comment lines at 100 columns, list items indented two more") {
    const std::string words = "a" + std::string(60, 'b') + " " + std::string(40, 'c') + " d";
    CHECK(wrap_comment(" * " + words) == " * a" + std::string(60, 'b') + "\n * " + std::string(40, 'c') + " d");
    CHECK(wrap_comment(" *   " + words) == " *   a" + std::string(60, 'b') + "\n *     " + std::string(40, 'c') + " d");
    CHECK(wrap_comment(" * short\n *   item") == " * short\n *   item");  // lines that fit stay as they are
    CHECK_THROWS_AS(wrap_comment("not a comment line"), std::logic_error);
}
