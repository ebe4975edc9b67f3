// empcc verify's library side: the generated controllers of tests/CMakeLists.txt (loaded as
// `empcc verify` loads them) against the online reference QP, and corrupted copies of them,
// which it must reject.
#include "engine/sampled_check.hpp"
#include "reference/reference_qp.hpp"
#include "tools/native.hpp"
#include "tools/controller_dir.hpp"
#include "crane/qp.hpp"
#include "tools/verify.hpp"
#include "emit/emit.hpp"
#include "empcc_pwa.h"  // runtime_c/: the tree's node kinds
#include "pipeline/pipeline.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>

#include "support/controllers.hpp"
#include "support/problems.hpp"
#include "support/scratch.hpp"

using namespace empcc;
namespace fs = std::filesystem;

namespace {

using test::generated;
using test::read_text;

struct Problem {
    CraneProblem pb;
    MpQP qp;
    Partition part;
    explicit Problem(const std::string& file)
        : pb(load_crane_problem(file)),
          qp(to_mpqp(build_crane_qp(pb), pb.domain)),
          part(solve_certified(qp, reference_oracle()).partition) {}
};

const Problem& gen_problem() {
    static const Problem p(EMPCC_GEN_CONFIG);
    return p;
}

const VerifySet& set_named(const VerifyReport& r, const std::string& name) {
    const auto it = std::find_if(r.sets.begin(), r.sets.end(), [&](const VerifySet& s) { return s.name == name; });
    REQUIRE(it != r.sets.end());
    return *it;
}

// A copy of generated controller `prefix` in a fresh directory, with every entry of the C
// array `table` passed through edit(index, entry).
std::string corrupted_copy(const std::string& prefix, const std::string& name, const std::string& table,
                           const std::function<std::string(std::size_t, const std::string&)>& edit) {
    const fs::path dir = empcc_test::scratch_dir() / ("empcc_test_verify_" + name);
    fs::remove_all(dir);
    fs::copy(generated(prefix), dir);
    const fs::path c_file = dir / (prefix + "_mpc.c");
    std::string text = read_text(c_file);
    const std::size_t open = text.find('{', text.find(prefix + "_" + table + "["));
    const std::size_t close = text.find('}', open);
    REQUIRE(close != std::string::npos);
    std::string body;
    std::size_t index = 0;
    std::stringstream entries(text.substr(open + 1, close - open - 1));
    for (std::string e; std::getline(entries, e, ',');) {
        const std::size_t first = e.find_first_not_of(" \n");
        body += (index ? "," : "") + e.substr(0, first) + edit(index, e.substr(first));
        ++index;
    }
    text.replace(open + 1, close - open - 1, body);
    std::ofstream(c_file) << text;
    test::rewrite_manifest(dir);  // a consistent controller with a wrong table: verify must catch it by comparing
    return dir.string();
}

// The tree table of controller `prefix` with every leaf sent to "no region" (law `laws`):
// the nodes read in order (empcc_pwa.h, EMPCC_NODE_*), their leaf codes and packed laws replaced.
std::vector<std::string> tree_without_laws(const std::string& prefix) {
    const std::string text = read_text(fs::path(generated(prefix)) / (prefix + "_mpc.c"));
    const std::string config = read_text(fs::path(generated(prefix)) / (prefix + "_mpc_config.h"));
    std::string guard = prefix;
    for (char& ch : guard) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    const std::string tree_entries = define_value(config, guard + "_MPC_TREE_ENTRIES"),
                      n_laws = define_value(config, guard + "_MPC_N_LAWS");
    REQUIRE(!tree_entries.empty());
    REQUIRE(!n_laws.empty());
    const unsigned long n_tree = std::stoul(tree_entries), laws = std::stoul(n_laws);
    // found by hand: std::regex recurses per character and overflows the stack on the array
    const std::size_t at = text.find(prefix + "_tree[");
    REQUIRE(at != std::string::npos);
    const unsigned half = text.compare(at - 9, 9, "uint16_t ") == 0 ? 8 : 16;
    const std::size_t open = text.find('{', at), close = text.find('}', open);
    std::vector<unsigned long> e;
    std::stringstream entries(text.substr(open + 1, close - open - 1));
    for (std::string s; std::getline(entries, s, ',');) e.push_back(std::stoul(s));
    REQUIRE(e.size() >= n_tree);
    const unsigned long none = n_tree + laws;
    for (std::size_t o = 0; o < n_tree;) {
        switch (e[o] & 3u) {
            case EMPCC_NODE_LEAVES:
                e[o + 1] = laws | laws << half;
                o += 2;
                break;
            case EMPCC_NODE_LEAVES_WIDE:
                e[o + 1] = e[o + 2] = none;
                o += 3;
                break;
            default:
                if (e[o + 1] >= n_tree) e[o + 1] = none;
                o += 2;
        }
    }
    std::vector<std::string> out;
    for (const unsigned long x : e) out.push_back(std::to_string(x) + "u");
    return out;
}

}  // namespace

TEST_CASE("verify: the generated float controllers match the online QP at every point", "[verify]") {
    const Problem sim(EMPCC_SIM_CONFIG);
    for (const auto& [problem, prefix] : {std::pair{&gen_problem(), "tf"}, std::pair{&sim, "sb"}}) {
        const NativeController c = NativeController::load(generated(prefix));
        VerifyOptions opt;
        opt.samples = 5000;
        const VerifyReport r = verify_controller(problem->qp, &problem->pb, &problem->part, c, opt);
        INFO(prefix << ": max |du0| " << r.overall.max_error << " N (99.9% " << r.overall.p999_error << "), "
                    << r.overall.failures << " failures: " << r.overall.failure);
        CHECK(r.tol == Approx(1e-3 * 150));
        CHECK(r.passed());
        REQUIRE(r.sets.size() == 6);
        CHECK(set_named(r, "random").points == 5000);
        // NaN and Inf answered NONFINITE with U_SAFE, the rest of the hostile set clamped.
        const VerifySet& hostile = set_named(r, "outside, NaN");
        const std::vector<Eigen::VectorXd> hp = hostile_points(problem->qp.theta_box);
        CHECK(hostile.infeasible ==
              static_cast<std::size_t>(
                  std::count_if(hp.begin(), hp.end(), [](const Eigen::VectorXd& t) { return !t.allFinite(); })));
        CHECK(hostile.clamped == hostile.compared);
        CHECK(set_named(r, "near facets").compared > problem->part.regions.size());
        CHECK(set_named(r, "jog forward").compared == 1500);  // 15 s at Ts = 10 ms, inside the box
        CHECK(set_named(r, "jog backward").compared == 1500);
        CHECK(r.overall.points == r.overall.compared + hostile.infeasible);  // no infeasible theta in these boxes
        // Compared at what the float controller receives: theta rounded to float.
        for (const VerifySet& s : r.sets) CHECK(s.worst_theta == s.worst_theta.cast<float>().cast<double>());
        WARN(prefix << ": max |du0| " << r.overall.max_error << " N, 99.9% " << r.overall.p999_error << " N over "
                    << r.overall.compared << " points");
    }
}

TEST_CASE("verify: the double controller matches to 1e-6 u_max except in slivers", "[verify]") {
    const Problem& p = gen_problem();
    const NativeController c = NativeController::load(generated("td"));
    VerifyOptions opt;
    opt.samples = 5000;
    const VerifyReport r = verify_controller(p.qp, &p.pb, &p.part, c, opt);
    CHECK(r.tol == Approx(1e-6 * 150));
    for (const VerifySet& s : r.sets) {
        INFO(s.name << ": max |du0| " << s.max_error << " N");
        CHECK(s.failures == 0);
        if (s.name != "thin regions") CHECK(s.passed(r.tol));
    }
    // Thin parts of regions are served by another law of their cell only within thin_tol
    // (generate: 1e-7 u_max for double), except below the 1e-9 accuracy of the tree's LP
    // radii, where no split can be trusted: seen 3.2e-4 N in a region of radius 1e-10 (gain
    // ~3e6 N per unit). Bounded here by the float tolerance.
    const VerifySet& thin = set_named(r, "thin regions");
    CHECK(thin.max_error <= 1e-3 * 150);
    WARN("double: thin regions max |du0| " << thin.max_error << " N, elsewhere "
                                           << set_named(r, "near facets").max_error << " N near facets");
}

TEST_CASE("verify: a controller with one law coefficient changed by 1 N fails", "[verify]") {
    const Problem& p = gen_problem();
    // Law 0's u_c (entry 4: K0 has 4 entries) moved by 1 N, well above the 0.15 N tolerance.
    const std::string dir = corrupted_copy("tf", "law", "laws", [](std::size_t i, const std::string& e) {
        return i == 4 ? std::to_string(std::stod(e) + 1.0) + "f" : e;
    });
    const NativeController c = NativeController::load(dir);
    VerifyOptions opt;
    opt.samples = 2000;
    const VerifyReport r = verify_controller(p.qp, &p.pb, &p.part, c, opt);
    CHECK_FALSE(r.passed());
    CHECK(r.overall.max_error == Approx(1.0).epsilon(0.02));
    CHECK(r.overall.failures == 0);  // wrong values, not wrong statuses
    fs::remove_all(dir);
}

TEST_CASE("verify: statuses: NO_REGION exactly where the QP is infeasible, CLAMPED compared at the clamped theta",
          "[verify]") {
    const NativeController good = NativeController::load(generated("tf"));
    // Every leaf sent to "no region": NO_REGION everywhere in the box.
    const std::vector<std::string> no_laws = tree_without_laws("tf");
    const std::string dir =
        corrupted_copy("tf", "leaves", "tree", [&](std::size_t i, const std::string&) { return no_laws.at(i); });
    const NativeController none = NativeController::load(dir);
    // The paper crane at c = 5 with the velocity limit on all 100 steps: the state of the CLI
    // test is infeasible there (tests/cli/run_cli_tests.sh), the origin is not.
    const MpQP c5 = to_mpqp(build_crane_qp(test::paper_crane(5)), test::paper_crane(5).domain);
    const Eigen::Vector4d infeasible(1.1263386658981156, 0.11976186959993179, 0.98217960539375415,
                                     -0.032043919168433188);
    const std::vector<Eigen::VectorXd> points = {infeasible, Eigen::Vector4d::Zero(), Eigen::Vector4d(5, 0, 0, 0)};

    const VerifySet s = compare_with_reference(c5, none, "no region", points);
    CHECK(s.infeasible == 1);  // agreement at the infeasible state
    CHECK(s.clamped == 1);  // (5, 0, 0, 0) is outside the box: compared at (1.2, 0, 0, 0)
    CHECK(s.failures == 2);  // the origin and the clamped point: a feasible QP without a region
    CHECK_THAT(s.failure, Catch::Contains("the QP is feasible"));
    CHECK_FALSE(s.passed(1.0));

    const VerifySet g = compare_with_reference(c5, good, "good", points);
    CHECK(g.failures == 1);  // the infeasible state, where this controller (of another QP) has a law
    CHECK_THAT(g.failure, Catch::Contains("the QP is infeasible, the controller returned status 0"));
    CHECK(g.compared == 2);  // the origin and the clamped point
    CHECK(g.clamped == 1);
    fs::remove_all(dir);
}

TEST_CASE("verify: a controller whose box was edited fails: the settings differ, it clamps inside the box",
          "[verify]") {
    const Problem& p = gen_problem();
    // w1's lower bound -1.2 -> 0.5: the controller now clamps every backward reference to 0.5,
    // pushing where the MPC pulls.
    const std::string dir = corrupted_copy(
        "tf", "box", "box_lo", [](std::size_t i, const std::string& e) { return i == 3 ? std::string("0.5f") : e; });
    const NativeController c = NativeController::load(dir);
    CHECK(c.box_lo()(3) == 0.5);
    VerifyOptions opt;
    opt.samples = 2000;
    const VerifyReport r = verify_controller(p.qp, &p.pb, &p.part, c, opt);
    CHECK_FALSE(r.passed());
    REQUIRE(r.mismatches.size() == 1);
    CHECK_THAT(r.mismatches[0],
               Catch::Contains("box of theta[3] (w1) lower: the controller has 0.5, the problem -1.2"));
    // w1 in [-1.2, 0.5) is inside the problem's box: CLAMPED there is a failure by itself.
    CHECK(set_named(r, "random").clamped > 0);
    CHECK(set_named(r, "random").failures == set_named(r, "random").clamped);
    CHECK_THAT(set_named(r, "random").failure, Catch::Contains("CLAMPED (status 1) inside the problem's box"));
    const NativeController good = NativeController::load(generated("tf"));
    CHECK(setting_mismatches(p.qp, &p.pb, good).empty());
    fs::remove_all(dir);
}

TEST_CASE("controllers load only whole: a missing manifest, a file of another generation, leftovers", "[verify]") {
    const fs::path dir = empcc_test::scratch_dir() / "empcc_test_manifest";
    fs::remove_all(dir);
    fs::copy(generated("tf"), dir);
    CHECK_NOTHROW(NativeController::load(dir.string()));
    {  // one table entry changed behind the manifest's back
        std::ofstream(dir / "tf_mpc.c", std::ios::app) << "/* edited */\n";
    }
    CHECK_THROWS_WITH(
        NativeController::load(dir.string()),
        Catch::Contains("tf_mpc.c differs from empcc_manifest.txt (files of two generations, or edited)"));
    fs::remove(dir / controller_manifest);  // a generate stopped before its last step
    CHECK_THROWS_WITH(NativeController::load(dir.string()),
                      Catch::Contains("no empcc_manifest.txt: not a complete controller"));
    // write_controller removes the old manifest and leftover temporaries first, the manifest last.
    std::vector<GeneratedFile> files;
    for (const std::string& f : controller_files("tf", false))
        files.push_back({f, read_text(fs::path(generated("tf")) / f)});
    std::ofstream(dir / "tf_mpc.c.empcc-tmp") << "half-written";
    write_controller(dir.string(), files);
    CHECK_FALSE(fs::exists(dir / "tf_mpc.c.empcc-tmp"));
    CHECK(read_text(dir / "tf_mpc.c") == read_text(fs::path(generated("tf")) / "tf_mpc.c"));
    CHECK_NOTHROW(NativeController::load(dir.string()));
    fs::remove_all(dir);
}

TEST_CASE("verify: w1 only the operator's values: exact at the nearest value, not at w1 itself", "[verify]") {
    const LoadedProblem op = load_problem(EMPCC_OP_CONFIG);
    REQUIRE(op.levels.active());
    const double alpha = op.levels.values.back();
    CHECK(op.levels.values == std::vector<double>{-alpha, 0.0, alpha});
    const NativeController c = NativeController::load(generated("to"));
    const Partition part = partition_of(op, PartitionOptions{});
    VerifyOptions opt;
    opt.samples = 5000;
    opt.levels = op.levels;
    const VerifyReport r = verify_controller(op.mpqp, &op.crane, &part, c, opt);
    INFO("max |du0| " << r.overall.max_error << " N, " << r.overall.failures << " failures: " << r.overall.failure);
    CHECK(r.passed());
    CHECK(set_named(r, "near facets").compared > part.regions.size());
    // The same controller compared with the QP at w1 itself: off the three values it answers
    // for the nearest one, which a continuous-w1 check must catch.
    opt.levels = {};
    const VerifyReport off = verify_controller(op.mpqp, &op.crane, &part, c, opt);
    CHECK_FALSE(off.passed());
    CHECK(set_named(off, "random").max_error > 10 * off.tol);
    // Within a slab u0 does not depend on w1.
    for (const double w : {0.6 * alpha, alpha, 0.9 * 1.2}) {
        double u_at = 0, u_level = 0;
        c.eval(Eigen::Vector4d(0.1, 0.02, -0.1, w), u_at);
        c.eval(Eigen::Vector4d(0.1, 0.02, -0.1, alpha), u_level);
        CHECK(u_at == u_level);
    }
}

TEST_CASE("levels: the slabs tile the w1 range, snap picks the nearest value", "[verify]") {
    ReferenceLevels l;
    l.index = 3;
    l.values = {-0.5, 0.0, 0.5};
    ParamBox box;
    box.lo = Eigen::Vector4d(-1, -1, -1, -0.6);
    box.hi = Eigen::Vector4d(1, 1, 1, 0.6);
    CHECK(l.slab(0, box) == std::pair<double, double>{-0.6, -0.25});
    CHECK(l.slab(1, box) == std::pair<double, double>{-0.25, 0.25});
    CHECK(l.slab(2, box) == std::pair<double, double>{0.25, 0.6});
    CHECK(l.snap(Eigen::Vector4d(1, 2, 3, 0.26))(3) == 0.5);
    CHECK(l.snap(Eigen::Vector4d(1, 2, 3, 0.25))(3) == 0.0);  // a tie goes to the smaller |value|
    CHECK(l.snap(Eigen::Vector4d(1, 2, 3, -0.3)) == Eigen::Vector4d(1, 2, 3, -0.5));
    CHECK(ReferenceLevels{}.snap(Eigen::Vector4d(1, 2, 3, 0.3))(3) == 0.3);
}
