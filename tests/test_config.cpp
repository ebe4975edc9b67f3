// Problem-file parsing: the shipped examples, and one check per validation rule that
// the message names the field path and the offending value.
#include "crane/crane_file.hpp"
#include "pipeline/pipeline.hpp"

#include "core/error.hpp"
#include "support/scratch.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <functional>

namespace {

using Catch::Matchers::Contains;
using nlohmann::json;

std::string example(const std::string& name) { return std::string(EMPCC_SOURCE_DIR) + "/examples/" + name; }

json example_json(const std::string& name) {
    std::ifstream in(example(name));
    return json::parse(in);
}

// The InputError message for `text`; "no error" makes a CHECK_THAT fail readably.
template <class Parse>
std::string error_of(Parse parse, const std::string& text) {
    try {
        parse(text, "test.json");
    } catch (const empcc::InputError& e) {
        return e.what();
    }
    return "no error";
}

std::string crane_text_error(const std::string& text) { return error_of(empcc::parse_crane_problem, text); }
std::string mpqp_text_error(const std::string& text) { return error_of(empcc::parse_mpqp, text); }

// The paper crane with one edit applied.
std::string crane_error(const std::function<void(json&)>& edit) {
    json j = example_json("paper_crane.json");
    edit(j);
    return crane_text_error(j.dump());
}

std::string mpqp_error(const std::function<void(json&)>& edit) {
    json j = example_json("double_integrator_mpqp.json");
    edit(j);
    return mpqp_text_error(j.dump());
}

// json cannot hold inf, so the literal is spliced into the text in place of "@".
std::string with_overflow(json j) {
    std::string s = j.dump();
    s.replace(s.find("\"@\""), 3, "1e999");
    return s;
}

}  // namespace

TEST_CASE("paper_crane.json loads with the documented values and defaults", "[config]") {
    const auto p = empcc::load_crane_problem(example("paper_crane.json"));
    CHECK(p.source == example("paper_crane.json"));
    CHECK(p.crane.mC == 38);
    CHECK(p.crane.mp == 10);
    CHECK(p.crane.l == 1.5);
    CHECK(p.crane.Cc == 20);
    CHECK(p.crane.Cp == 0.1);
    CHECK(p.crane.g == 9.81);
    CHECK(p.limits.u_min == -150);
    CHECK(p.limits.u_max == 150);
    CHECK(p.limits.xdot_min == -1.2);
    CHECK(p.limits.xdot_max == 1.2);
    CHECK(p.mpc.Ts == 0.01);
    CHECK(p.mpc.p == 100);
    CHECK(p.mpc.c == 50);
    CHECK(p.mpc.lambda2 == 5e-4);
    CHECK(p.mpc.lambda_u == 1e-6);
    CHECK(p.mpc.tail == empcc::Tail::Zero);
    CHECK(p.mpc.reference == empcc::ReferenceHandling::Continuous);
    CHECK(p.mpc.blocks == std::vector<int>(50, 1));
    REQUIRE(p.mpc.velocity_steps.size() == 100);
    for (int k = 0; k < 100; ++k) CHECK(p.mpc.velocity_steps[k] == k + 1);
    CHECK(p.dx_max == 0.5);
    CHECK(p.domain.names == std::vector<std::string>{"cart_velocity", "sway_angle", "sway_rate", "w1"});
    CHECK(p.domain.lo == Eigen::Vector4d(-1.2, -0.3, -1, -1.2));
    CHECK(p.domain.hi == Eigen::Vector4d(1.2, 0.3, 1, 1.2));
}

TEST_CASE("paper_crane_errors.json holds the plant with parameter errors", "[config]") {
    const auto p = empcc::load_crane_problem(example("paper_crane_errors.json"));
    CHECK(p.crane.mC == 45);
    CHECK(p.crane.Cc == 25);
    CHECK(p.crane.Cp == 0.2);
    CHECK(p.crane.l == 1.3);
    CHECK(p.crane.mp == 12);
    CHECK(p.crane.g == 9.81);
    CHECK(p.mpc.p == 100);
    CHECK(p.mpc.c == 50);
    CHECK(p.domain.hi == Eigen::Vector4d(1.2, 0.3, 1, 1.2));
}

TEST_CASE("double_integrator_mpqp.json loads with the right dimensions", "[config]") {
    const auto q = empcc::load_mpqp(example("double_integrator_mpqp.json"));
    CHECK(q.n_vars() == 2);
    CHECK(q.n_rows() == 4);
    CHECK(q.n_params() == 2);
    CHECK(q.H(0, 0) == 9.02);
    CHECK(q.H(0, 1) == 3.5);
    CHECK(q.F(0, 1) == 11);
    CHECK(q.S.rows() == 4);
    CHECK(q.S.cols() == 2);
    CHECK(q.theta_box.lo == Eigen::Vector2d(-5, -5));
    CHECK(q.theta_box.names == std::vector<std::string>{"position", "velocity"});
    CHECK(q.row_names.size() == 4);
}

TEST_CASE("detect_problem_kind tells crane from mpQP files", "[config]") {
    CHECK(empcc::detect_problem_kind(example("paper_crane.json")) == empcc::ProblemKind::Crane);
    CHECK(empcc::detect_problem_kind(example("paper_crane_errors.json")) == empcc::ProblemKind::Crane);
    CHECK(empcc::detect_problem_kind(example("double_integrator_mpqp.json")) == empcc::ProblemKind::MpQP);

    const auto path = (empcc_test::scratch_dir() / "empcc_test_neither.json").string();
    std::ofstream(path) << R"({"x": 1})";
    CHECK_THROWS_WITH(empcc::detect_problem_kind(path), Contains(path) && Contains("neither a crane file"));
    std::filesystem::remove(path);
}

TEST_CASE("unreadable or malformed files name the file", "[config]") {
    CHECK_THROWS_WITH(empcc::load_crane_problem("/nonexistent/x.json"),
                      Contains("/nonexistent/x.json: cannot open file"));
    CHECK_THROWS_WITH(empcc::detect_problem_kind("/nonexistent/x.json"), Contains("/nonexistent/x.json"));
    CHECK_THAT(crane_text_error("{\"crane\": "), Contains("test.json: invalid JSON") && Contains("parse error"));
    CHECK_THAT(mpqp_text_error("[1,"), Contains("test.json: invalid JSON"));
}

TEST_CASE("hostile JSON: deep nesting, a key twice, a NUL byte are refused before any field", "[config]") {
    // 80,000 levels overflowed the stack formatting the message; 64 are allowed.
    const std::string deep = std::string(80000, '[') + std::string(80000, ']');
    CHECK_THAT(crane_text_error(deep), Contains("test.json: invalid JSON: nested deeper than 64 levels at offset 64"));
    CHECK_THAT(mpqp_text_error(std::string(64, '[') + std::string(64, ']')), !Contains("nested deeper"));
    // Brackets inside strings do not count.
    CHECK_THAT(crane_text_error("{\"description\": \"" + std::string(100, '[') + "\"}"), !Contains("nested deeper"));
    std::string text = example_json("paper_crane.json").dump();
    const std::string l = "\"l\":1.5";
    REQUIRE(text.find(l) != std::string::npos);
    CHECK_THAT(crane_text_error(std::string(text).replace(text.find(l), l.size(), l + ",\"l\":0.05")),
               Contains("test.json: invalid JSON: key \"l\" appears twice in one object"));
    // The same key in two objects is fine (crane.l here, and no other l).
    CHECK(crane_text_error(text) == "no error");
    CHECK_THAT(crane_text_error(text + std::string(1, '\0') + "garbage"),
               Contains("test.json: invalid JSON: NUL byte at offset"));
    CHECK_THAT(crane_text_error(text + " garbage"), Contains("test.json: invalid JSON"));
}

TEST_CASE("what is built from the fields is checked too: sampling against the sway, size, finite QP", "[config]") {
    // The paper crane swings with a 2.186 s period: Ts must stay below half of it.
    CHECK_THAT(
        crane_error([](json& j) { j["mpc"]["Ts"] = 1.5; }),
        Contains("mpc.Ts = 1.5: must be shorter than half the pendulum's natural period") && Contains("= 2.18606 s"));
    CHECK(crane_error([](json& j) { j["mpc"]["Ts"] = 1.0; }) == "no error");
    // Within the fields' ranges, a rope so short that it swings faster than Ts can sample.
    CHECK_THAT(crane_error([](json& j) {
                   j["crane"]["l"] = 0.01;
                   j["crane"]["g"] = 100;
                   j["mpc"]["Ts"] = 0.05;
               }),
               Contains("mpc.Ts = 0.05: must be shorter") && Contains("= 0.0559051 s"));
    // At most 500 decision variables.
    CHECK_THAT(crane_error([](json& j) {
                   j["mpc"]["p"] = 1000;
                   j["mpc"]["c"] = 600;
               }),
               Contains("mpc.c = 600: 600 moves: at most 500 decision variables"));
    CHECK(crane_error([](json& j) {
              j["mpc"]["p"] = 1000;
              j["mpc"]["c"] = 600;
              j["mpc"]["blocks"] = {300, 300};
          }) == "no error");
    // The QP itself: finite entries of bounded size, a Hessian the double solvers can honour.
    empcc::MpQP q = empcc::parse_mpqp(example_json("double_integrator_mpqp.json").dump(), "di.json");
    CHECK_NOTHROW(empcc::check_solvable(q, "di.json"));
    empcc::MpQP big = q;
    big.H *= 1e300;
    CHECK_THROWS_WITH(empcc::check_solvable(big, "di.json"),
                      Contains("di.json: the QP's H has an entry") && Contains("at most 1e+150"));
    empcc::MpQP flat = q;
    flat.H << 1, 0, 0, 1e-13;
    CHECK_THROWS_WITH(empcc::check_solvable(flat, "di.json"), Contains("condition number of at most 1e+12"));
    empcc::MpQP wide = q;
    wide.b(0) = 1e200;
    CHECK_THROWS_WITH(empcc::check_solvable(wide, "di.json"), Contains("the QP's b has an entry 1e+200"));
}

TEST_CASE("crane: missing required field", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["crane"].erase("mC"); }),
               Contains("test.json: crane.mC: missing required field"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"].erase("lambda_u"); }), Contains("mpc.lambda_u: missing"));
    CHECK_THAT(crane_error([](json& j) { j.erase("limits"); }), Contains("test.json: limits: missing"));
    CHECK_THAT(crane_error([](json& j) { j.erase("dx_max"); }), Contains("test.json: dx_max: missing"));
}

TEST_CASE("crane: unknown field", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["crane"]["foo"] = 1; }), Contains("test.json: crane.foo: unknown field"));
    CHECK_THAT(crane_error([](json& j) { j["bar"] = 1; }), Contains("test.json: bar: unknown field"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["N"] = 1; }), Contains("mpc.N: unknown field"));
    CHECK_THAT(crane_error([](json& j) { j["domain"]["x"] = {0, 1}; }), Contains("domain.x: unknown field"));
}

TEST_CASE("crane: wrong types", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["crane"]["mC"] = "38"; }), Contains("crane.mC = \"38\": number expected"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["p"] = 50.5; }), Contains("mpc.p = 50.5: integer expected"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["tail"] = 1; }), Contains("mpc.tail = 1: string expected"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["reference"] = "jog"; }),
               Contains("mpc.reference = \"jog\": must be \"continuous\" or \"operator\""));
    CHECK_THAT(crane_error([](json& j) { j["description"] = true; }), Contains("description = true: string expected"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["blocks"] = 50; }), Contains("mpc.blocks = 50: array expected"));
    CHECK_THAT(crane_error([](json& j) {
                   j["mpc"]["blocks"] = {25, 25.0};
               }),
               Contains("mpc.blocks[1] = 25.0: integer expected"));
    CHECK_THAT(crane_error([](json& j) { j["crane"] = 5; }), Contains("crane = 5: object expected"));
    CHECK_THAT(crane_text_error("[1]"), Contains("test.json: (top level) = [1]: object expected"));
}

TEST_CASE("crane: non-finite numbers and integers overflowing int", "[config]") {
    json j = example_json("paper_crane.json");
    j["crane"]["mC"] = "@";
    CHECK_THAT(crane_text_error(with_overflow(j)), Contains("test.json: invalid JSON") && Contains("1e999"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["p"] = 3000000000LL; }),
               Contains("mpc.p = 3000000000: integer out of range"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["c"] = -3000000000LL; }),
               Contains("mpc.c = -3000000000: integer out of range"));
}

TEST_CASE("crane: physical parameters and Ts must be positive", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["crane"]["mC"] = 0; }), Contains("crane.mC = 0: must be > 0"));
    CHECK_THAT(crane_error([](json& j) { j["crane"]["mp"] = -1; }), Contains("crane.mp = -1: must be > 0"));
    CHECK_THAT(crane_error([](json& j) { j["crane"]["l"] = 0; }), Contains("crane.l = 0: must be > 0"));
    CHECK_THAT(crane_error([](json& j) { j["crane"]["g"] = -9.81; }), Contains("crane.g = -9.81: must be > 0"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["Ts"] = 0; }), Contains("mpc.Ts = 0: must be > 0"));
}

TEST_CASE("crane: friction and weights must be non-negative", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["crane"]["Cc"] = -0.5; }), Contains("crane.Cc = -0.5: must be >= 0"));
    CHECK_THAT(crane_error([](json& j) { j["crane"]["Cp"] = -0.1; }), Contains("crane.Cp = -0.1: must be >= 0"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["lambda2"] = -1e-9; }),
               Contains("mpc.lambda2 = -1e-09: must be >= 0"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["lambda_u"] = -1; }), Contains("mpc.lambda_u = -1: must be >= 0"));
    CHECK_THAT(crane_error([](json& j) { j["crane"]["Cp"] = 0; }), Contains("no error"));
}

TEST_CASE("crane: limits must satisfy min < max", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["limits"]["u_min"] = 150; }),
               Contains("limits.u_min = 150: must be < limits.u_max (= 150)"));
    CHECK_THAT(crane_error([](json& j) { j["limits"]["xdot_min"] = 2; }),
               Contains("limits.xdot_min = 2: must be < limits.xdot_max (= 1.2)"));
}

TEST_CASE("crane: horizons must satisfy 1 <= c <= p <= 5000", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["p"] = 0; }), Contains("mpc.p = 0: must satisfy 1 <= p <= 5000"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["p"] = 5001; }), Contains("mpc.p = 5001: must satisfy"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["c"] = 120; }),
               Contains("test.json: mpc.c = 120: must satisfy 1 <= c <= p (p = 100)"));
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["c"] = 0; }), Contains("mpc.c = 0: must satisfy"));
}

TEST_CASE("crane: move blocks", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["blocks"] = json::array(); }),
               Contains("mpc.blocks = []: must not be empty"));
    CHECK_THAT(crane_error([](json& j) {
                   j["mpc"]["blocks"] = {10, 0, 40};
               }),
               Contains("mpc.blocks[1] = 0: must be >= 1"));
    CHECK_THAT(crane_error([](json& j) {
                   j["mpc"]["blocks"] = {10, 20, 19};
               }),
               Contains("mpc.blocks = [10,20,19]: block lengths sum to 49, but must sum to c = 50"));

    json j = example_json("paper_crane.json");
    j["mpc"]["blocks"] = {10, 20, 20};
    CHECK(empcc::parse_crane_problem(j.dump(), "t").mpc.blocks == std::vector<int>{10, 20, 20});
}

TEST_CASE("crane: velocity steps", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["velocity_steps"] = json::array(); }),
               Contains("mpc.velocity_steps = []: must not be empty"));
    CHECK_THAT(crane_error([](json& j) {
                   j["mpc"]["velocity_steps"] = {0, 5};
               }),
               Contains("mpc.velocity_steps[0] = 0: must satisfy 1 <= step <= p (p = 100)"));
    CHECK_THAT(crane_error([](json& j) {
                   j["mpc"]["velocity_steps"] = {1, 101};
               }),
               Contains("mpc.velocity_steps[1] = 101: must satisfy 1 <= step <= p"));
    CHECK_THAT(crane_error([](json& j) {
                   j["mpc"]["velocity_steps"] = {1, 5, 5};
               }),
               Contains("mpc.velocity_steps[2] = 5: must be > the previous entry (5)"));

    json j = example_json("paper_crane.json");
    j["mpc"]["velocity_steps"] = {1, 10, 100};
    CHECK(empcc::parse_crane_problem(j.dump(), "t").mpc.velocity_steps == std::vector<int>{1, 10, 100});
}

TEST_CASE("crane: tail", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["tail"] = "keep"; }),
               Contains("mpc.tail = \"keep\": must be \"zero\" or \"hold\""));
    json j = example_json("paper_crane.json");
    j["mpc"]["tail"] = "hold";
    CHECK(empcc::parse_crane_problem(j.dump(), "t").mpc.tail == empcc::Tail::Hold);
}

TEST_CASE("crane: dx_max must be positive", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["dx_max"] = 0; }), Contains("test.json: dx_max = 0: must be > 0"));
}

// Extreme but finite numbers used to pass and then abort GLPK (Ts = 1e-300, mC = 1e300) or give
// a meaningless alpha (xdot_max = 0, dx_max = 1e-300): each field has a physically generous range.
TEST_CASE("crane: numbers beyond their field's range are refused, naming it", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["mpc"]["Ts"] = 1e-300; }),
               Contains("test.json: mpc.Ts = 1e-300: must satisfy 0.0001 <= Ts <= 10 s ("));
    CHECK_THAT(crane_error([](json& j) { j["crane"]["mC"] = 1e300; }),
               Contains("crane.mC = 1e+300: must satisfy 0.01 <= mC <= 1e+06 kg"));
    CHECK_THAT(crane_error([](json& j) { j["crane"]["l"] = 1e-300; }),
               Contains("crane.l = 1e-300: must satisfy 0.01 <= l <= 1000 m"));
    CHECK_THAT(crane_error([](json& j) { j["crane"]["g"] = 1.7e308; }), Contains("crane.g = 1.7e+308: must satisfy"));
    CHECK_THAT(crane_error([](json& j) { j["crane"]["Cc"] = 1e9; }),
               Contains("crane.Cc = 1000000000.0: must satisfy 0 <= Cc <= 1e+08"));
    CHECK_THAT(crane_error([](json& j) { j["limits"]["xdot_max"] = 0; }),
               Contains("limits.xdot_max = 0: must satisfy 0 < xdot_max <= 100 m/s"));
    CHECK_THAT(crane_error([](json& j) { j["limits"]["xdot_min"] = 0.1; }),
               Contains("limits.xdot_min = 0.1: must satisfy -100 <= xdot_min < 0"));
    CHECK_THAT(crane_error([](json& j) { j["limits"]["u_min"] = 0; }),
               Contains("limits.u_min = 0: must satisfy -1e+08 <= u_min < 0 N"));
    CHECK_THAT(crane_error([](json& j) { j["limits"]["u_max"] = 2e8; }),
               Contains("limits.u_max = 200000000.0: must satisfy 0 < u_max <= 1e+08"));
    CHECK_THAT(crane_error([](json& j) { j["dx_max"] = 1e-300; }),
               Contains("dx_max = 1e-300: must satisfy 1e-06 <= dx_max <= 10000 m"));
    CHECK_THAT(crane_error([](json& j) {
                   j["domain"]["sway_angle"] = {-2, 0.3};
               }),
               Contains("domain.sway_angle[0] = -2: must satisfy -1.5 <= sway_angle <= 1.5 rad"));
    // The ends of the ranges are crane files like any other.
    CHECK(crane_error([](json& j) {
              j["mpc"]["Ts"] = 1e-4;
              j["dx_max"] = 1e-6;
          }) == "no error");
    CHECK(crane_error([](json& j) {
              j["crane"]["mC"] = 1e6;
              j["crane"]["mp"] = 1e6;
              j["crane"]["l"] = 1000;
          }) == "no error");
}

TEST_CASE("crane: domain intervals", "[config]") {
    CHECK_THAT(crane_error([](json& j) { j["domain"]["w1"] = {1}; }),
               Contains("domain.w1 = [1]: must be a 2-element array [lo, hi]"));
    CHECK_THAT(crane_error([](json& j) {
                   j["domain"]["sway_angle"] = {0.3, -0.3};
               }),
               Contains("domain.sway_angle = [0.3,-0.3]: must satisfy lo < hi"));
    CHECK_THAT(crane_error([](json& j) {
                   j["domain"]["sway_rate"] = {1, 1};
               }),
               Contains("domain.sway_rate = [1,1]: must satisfy lo < hi"));
    CHECK_THAT(crane_error([](json& j) { j["domain"]["cart_velocity"] = "all"; }),
               Contains("domain.cart_velocity = \"all\": array expected"));
    CHECK_THAT(crane_error([](json& j) {
                   j["domain"]["w1"] = {"a", 1};
               }),
               Contains("domain.w1[0] = \"a\": number expected"));
    CHECK_THAT(crane_error([](json& j) { j["domain"] = {0, 1}; }), Contains("domain = [0,1]: object expected"));

    json j = example_json("paper_crane.json");
    j["domain"]["sway_rate"] = {-2, 0.5};
    const auto box = empcc::parse_crane_problem(j.dump(), "t").domain;
    CHECK(box.lo == Eigen::Vector4d(-1.2, -0.3, -2, -1.2));
    CHECK(box.hi == Eigen::Vector4d(1.2, 0.3, 0.5, 1.2));
}

// The paper crane with a hoist over [0.5, 3] m at 0.5 m/s and 0.5 m/s^2.
void add_hoist(json& j) { j["hoist"] = {{"l_min", 0.5}, {"l_max", 3}, {"v_max", 0.5}, {"a_max", 0.5}}; }

TEST_CASE("crane: the optional hoist section", "[config]") {
    json j = example_json("paper_crane.json");
    CHECK_FALSE(empcc::parse_crane_problem(j.dump(), "t").hoist.has_value());
    add_hoist(j);
    const empcc::CraneProblem pb = empcc::parse_crane_problem(j.dump(), "t");
    REQUIRE(pb.hoist.has_value());
    CHECK(pb.hoist->l_min == 0.5);
    CHECK(pb.hoist->l_max == 3);
    CHECK(pb.hoist->v_max == 0.5);
    CHECK(pb.hoist->a_max == 0.5);
    CHECK(pb.crane.l == 1.5);  // the design length stays
}

TEST_CASE("crane: hoist fields missing, unknown, out of range, and the design length outside the range", "[config]") {
    const auto hoist_error = [](const std::function<void(json&)>& edit) {
        return crane_error([&edit](json& j) {
            add_hoist(j);
            edit(j);
        });
    };
    CHECK_THAT(hoist_error([](json& j) { j["hoist"].erase("v_max"); }),
               Contains("test.json: hoist.v_max: missing required field"));
    CHECK_THAT(hoist_error([](json& j) { j["hoist"].erase("l_min"); }),
               Contains("hoist.l_min: missing required field"));
    CHECK_THAT(hoist_error([](json& j) { j["hoist"]["speed"] = 1; }),
               Contains("test.json: hoist.speed: unknown field"));
    CHECK_THAT(hoist_error([](json& j) { j["hoist"] = 1; }), Contains("hoist = 1: object expected"));
    CHECK_THAT(hoist_error([](json& j) { j["hoist"]["l_min"] = 3; }),
               Contains("hoist.l_min = 3: must be < hoist.l_max (= 3)"));
    CHECK_THAT(hoist_error([](json& j) { j["hoist"]["v_max"] = 0; }), Contains("hoist.v_max = 0: must be > 0"));
    CHECK_THAT(hoist_error([](json& j) { j["hoist"]["a_max"] = -1; }), Contains("hoist.a_max = -1: must be > 0"));
    CHECK_THAT(hoist_error([](json& j) { j["hoist"]["v_max"] = 1e3; }),
               Contains("hoist.v_max = 1000.0: must satisfy 0.0001 <= v_max <= 100 m/s ("));
    CHECK_THAT(hoist_error([](json& j) { j["hoist"]["a_max"] = 1e-9; }),
               Contains("hoist.a_max = 1e-09: must satisfy 0.0001 <= a_max <= 100 m/s^2"));
    CHECK_THAT(hoist_error([](json& j) { j["hoist"]["l_max"] = 2e3; }),
               Contains("hoist.l_max = 2000.0: must satisfy 0.01 <= l_max <= 1000 m"));
    CHECK_THAT(hoist_error([](json& j) { j["hoist"]["l_min"] = 1e-3; }),
               Contains("hoist.l_min = 0.001: must satisfy 0.01 <= l_min"));
    CHECK_THAT(hoist_error([](json& j) { j["crane"]["l"] = 4; }),
               Contains("test.json: crane.l = 4: must lie in the hoist's rope-length range [hoist.l_min, hoist.l_max] "
                        "= [0.5, 3.0] m"));
    CHECK_THAT(hoist_error([](json& j) { j["crane"]["l"] = 0.4; }), Contains("crane.l = 0.4: must lie in"));
    // 2 cm of rope swings in 0.25 s (paper crane): Ts = 0.2 s cannot see it.
    CHECK_THAT(hoist_error([](json& j) {
                   j["hoist"]["l_min"] = 0.02;
                   j["mpc"]["Ts"] = 0.2;
               }),
               Contains("hoist.l_min = 0.02: the pendulum's natural period at the shortest rope"));
    CHECK(hoist_error([](json& j) {
              j["crane"]["l"] = 3;
              j["hoist"]["l_min"] = 0.01;
          }) == "no error");
}

TEST_CASE("mpQP: defaults for f, names and an empty constraint set", "[config]") {
    json j = example_json("double_integrator_mpqp.json");
    for (const char* key : {"f", "theta_names", "row_names"}) j.erase(key);
    j["A"] = j["b"] = j["S"] = json::array();
    const auto q = empcc::parse_mpqp(j.dump(), "t");
    CHECK(q.f == Eigen::Vector2d::Zero());
    CHECK(q.theta_box.names == std::vector<std::string>{"theta0", "theta1"});
    CHECK(q.n_rows() == 0);
    CHECK(q.A.cols() == 2);
    CHECK(q.S.cols() == 2);
    CHECK(q.row_names.empty());
}

TEST_CASE("mpQP: missing and unknown fields", "[config]") {
    CHECK_THAT(mpqp_error([](json& j) { j.erase("S"); }), Contains("test.json: S: missing required field"));
    CHECK_THAT(mpqp_error([](json& j) { j["Q"] = 1; }), Contains("test.json: Q: unknown field"));
}

TEST_CASE("mpQP: dimensions must be consistent", "[config]") {
    CHECK_THAT(mpqp_error([](json& j) {
                   j["f"] = {0, 0, 0};
               }),
               Contains("f = [0,0,0]: has 3 entries, expected n (size of H) = 2"));
    CHECK_THAT(mpqp_error([](json& j) { j["F"] = {{1, 2}}; }), Contains("F = [[1,2]]: has 1 rows, expected n"));
    CHECK_THAT(mpqp_error([](json& j) {
                   j["F"] = {json::array(), json::array()};
               }),
               Contains("F = [[],[]]: must have at least one column (d >= 1)"));
    CHECK_THAT(mpqp_error([](json& j) {
                   j["A"] = {{1, 0, 0}};
               }),
               Contains("A = [[1,0,0]]: has 3 columns, expected n (size of H) = 2"));
    CHECK_THAT(mpqp_error([](json& j) {
                   j["b"] = {1, 1, 1};
               }),
               Contains("b = [1,1,1]: has 3 entries, expected m (rows of A) = 4"));
    CHECK_THAT(mpqp_error([](json& j) { j["S"] = {{0, 0}}; }), Contains("S = [[0,0]]: has 1 rows, expected m"));
    CHECK_THAT(mpqp_error([](json& j) {
                   j["S"] = {{0}, {0}, {0}, {0}};
               }),
               Contains("has 1 columns, expected d (columns of F) = 2"));
    CHECK_THAT(mpqp_error([](json& j) { j["theta_min"] = {-5}; }),
               Contains("theta_min = [-5]: has 1 entries, expected d (columns of F) = 2"));
    CHECK_THAT(mpqp_error([](json& j) { j["row_names"] = {"a"}; }),
               Contains("row_names = [\"a\"]: has 1 entries, expected m (rows of A) = 4"));
    CHECK_THAT(mpqp_error([](json& j) {
                   j["theta_names"] = {"a", 1};
               }),
               Contains("theta_names[1] = 1: string expected"));
    CHECK_THAT(mpqp_error([](json& j) { j["A"] = json::array(); }),
               Contains("b = [1,1,1,1]: has 4 entries, expected m (rows of A) = 0"));
}

TEST_CASE("mpQP: matrices must be rectangular, H square and non-empty", "[config]") {
    CHECK_THAT(mpqp_error([](json& j) {
                   j["A"][2] = {1, 0, 0};
               }),
               Contains("A[2] = [1,0,0]: row has 3 entries, but A[0] has 2"));
    CHECK_THAT(mpqp_error([](json& j) { j["H"] = {{1, 0}}; }), Contains("H = [[1,0]]: must be square, is 1 x 2"));
    CHECK_THAT(mpqp_error([](json& j) { j["H"] = json::array(); }), Contains("H = []: must not be empty (n >= 1)"));
    CHECK_THAT(mpqp_error([](json& j) { j["H"][0] = 9.02; }), Contains("H[0] = 9.02: array expected"));
    CHECK_THAT(mpqp_error([](json& j) { j["H"][0][1] = "x"; }), Contains("H[0][1] = \"x\": number expected"));
}

TEST_CASE("mpQP: H must be symmetric to 1e-12 relative", "[config]") {
    CHECK_THAT(mpqp_error([](json& j) { j["H"][0][1] = 3.5 + 1e-9; }),
               Contains("H = [[9.02,3.500000001],[3.5,2.52]]: must be symmetric"));
    json j = example_json("double_integrator_mpqp.json");
    j["H"][0][1] = 3.5 * (1 + 1e-15);
    const auto q = empcc::parse_mpqp(j.dump(), "t");
    CHECK(q.H(0, 1) == q.H(1, 0));
}

TEST_CASE("mpQP: theta box must be non-empty, numbers finite", "[config]") {
    CHECK_THAT(mpqp_error([](json& j) { j["theta_min"][1] = 6; }),
               Contains("theta_max[1] = 5: must be > theta_min[1] = 6"));
    CHECK_THAT(mpqp_error([](json& j) { j["theta_max"][0] = -5; }),
               Contains("theta_max[0] = -5: must be > theta_min[0] = -5"));

    json j = example_json("double_integrator_mpqp.json");
    j["F"][1][0] = "@";
    CHECK_THAT(mpqp_text_error(with_overflow(j)), Contains("test.json: invalid JSON") && Contains("1e999"));
}
