// The library calls behind `empcc verify` and `empcc simulate`: the trust checks on a controller
// directory (tools/controller_trust.hpp) and the simulation's assembly (tools/simulate.hpp).
// Their controllers are lab rigs generated here in a fraction of a second each (27 regions),
// and copies of them edited as an attacker would (manifest rewritten to match). How the
// directory's files are parsed and sandboxed is test_untrusted_controller.cpp's.
#include "core/error.hpp"
#include "core/hash.hpp"
#include "crane/alpha.hpp"
#include "explore/explore.hpp"
#include "pipeline/pipeline.hpp"
#include "tools/controller_trust.hpp"
#include "tools/simulate.hpp"

#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "support/controllers.hpp"
#include "support/scratch.hpp"

using namespace empcc;
namespace fs = std::filesystem;

namespace {

std::string data(const std::string& name) { return std::string(EMPCC_SOURCE_DIR) + "/tests/data/" + name; }

// The full formulation (five moves, the velocity limit on every step) and a small one (two
// blocks of moves, the limit on steps 1-5), which is both a file of its own and a reduced
// formulation of the full one.
const std::string rig_full = data("lab_rig_c5.json"), rig_small = data("lab_rig_c5_b2v5.json");

// rig_small's own controller (prefix rs), as `empcc generate` writes it; generated once.
const fs::path& own_controller() {
    static const fs::path dir = [] {
        GenerateOptions go;
        go.prefix = "rs";
        return test::written(generate_controller(load_problem(rig_small), go).files, "tools_own");
    }();
    return dir;
}

// rig_small's tables as the reduced formulation of rig_full (prefix rr): what generate
// --flash-budget writes when explore chooses that candidate (explore/budget.cpp), the
// exploration left out.
const fs::path& reduced_controller() {
    static const fs::path dir = [] {
        const std::string text = test::read_text(rig_small);
        GenerateOptions go;
        go.prefix = "rr";
        // Any paragraph: the trust checks read the macros, never this text.
        go.formulation = DocParagraph("formulation_own");
        go.formulation_hash = text_hash(text);
        go.formulation_file = "rr_formulation.json";
        GenerateResult g = generate_controller(reformulated(load_problem(rig_full), load_crane_problem(rig_small)), go);
        g.files.push_back({go.formulation_file, text});
        return test::written(g.files, "tools_reduced");
    }();
    return dir;
}

// The config header's line `#define <macro> ...` replaced by `line`.
std::function<std::string(const std::string&)> replace_define(const std::string& macro, const std::string& line) {
    return [macro, line](std::string t) {
        const std::size_t at = t.find("#define " + macro + " ");
        REQUIRE(at != std::string::npos);
        return t.replace(at, t.find('\n', at) - at, line);
    };
}

// A crane file's text with the rope length `l` (its "l": 0.5 replaced).
std::string with_rope(std::string text, const std::string& l) {
    const std::string key = "\"l\": 0.5";
    REQUIRE(text.find(key) != std::string::npos);
    return text.replace(text.find(key), key.size(), "\"l\": " + l);
}

// A copy of the reduced controller whose formulation file is `text`, the header's hash and the
// manifest rewritten to match: a consistent directory, judged by its content.
fs::path dressed_formulation(const std::string& name, const std::string& text) {
    const fs::path dir = test::tampered_copy_of(reduced_controller(), name, "rr_formulation.json",
                                                [&](const std::string&) { return text; });
    const std::string config = test::read_text(dir / "rr_mpc_config.h");
    std::ofstream(dir / "rr_mpc_config.h") << replace_define(
        "RR_MPC_FORMULATION_HASH", "#define RR_MPC_FORMULATION_HASH \"" + text_hash(text) + "\"")(config);
    test::rewrite_manifest(dir);
    return dir;
}

// No control byte (below 0x20 or DEL): one line that cannot drive a terminal.
bool printable(const std::string& s) {
    return std::none_of(s.begin(), s.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
}

// The InputError's message (and a failure when there is none).
std::string refusal(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    FAIL("no InputError");
    return {};
}

}  // namespace

TEST_CASE("load_controller_for: the controller of the file itself is accepted, with no formulation of its own",
          "[tools]") {
    const LoadedProblem small = load_problem(rig_small);
    const TrustedController t = load_controller_for(small, own_controller().string());
    CHECK(t.controller.prefix() == "rs");
    CHECK(t.controller.input_hash() == file_hash(rig_small));
    CHECK_FALSE(t.formulation);
    CHECK(&t.solved(small) == &small);  // the tables solve the file's own mpQP
}

TEST_CASE("load_controller_for: a controller of another file is refused, naming both input hashes", "[tools]") {
    const std::string dir = own_controller().string();
    CHECK_THROWS_WITH(load_controller_for(load_problem(rig_full), dir),
                      Catch::Contains(dir + ": the controller was generated from another file (input hash " +
                                      file_hash(rig_small) + ", " + rig_full + " has " + file_hash(rig_full) + ")"));
    // The hash is of the bytes: the same problem with a newline added is another file (a file
    // edited after generation is refused whatever the edit).
    const fs::path copy = empcc_test::scratch_dir() / "empcc_test_tools_rig_small_edited.json";
    std::ofstream(copy) << test::read_text(rig_small) << "\n";
    CHECK_THROWS_WITH(load_controller_for(load_problem(copy.string()), dir),
                      Catch::Contains("generated from another file (input hash " + file_hash(rig_small) + ", " +
                                      copy.string() + " has " + file_hash(copy.string()) + ")"));
    fs::remove(copy);
}

TEST_CASE(
    "load_controller_for: the config header's macros: an edited input hash, a missing one, garbage in any, refused",
    "[tools]") {
    const LoadedProblem small = load_problem(rig_small);
    // The line of RS_MPC_<macro> replaced by `line`.
    const auto edited = [](const std::string& name, const std::string& macro, const std::string& line) {
        return test::tampered_copy_of(own_controller(), name, "rs_mpc_config.h",
                                      replace_define("RS_MPC_" + macro, line));
    };
    SECTION("another hash") {
        const fs::path dir = edited("tools_hash", "INPUT_HASH", "#define RS_MPC_INPUT_HASH \"0123456789abcdef\"");
        CHECK_THROWS_WITH(load_controller_for(small, dir.string()),
                          Catch::Contains("generated from another file (input hash 0123456789abcdef, " + rig_small));
        fs::remove_all(dir);
    }
    SECTION("no hash") {
        const fs::path dir = edited("tools_nohash", "INPUT_HASH", "#define RS_MPC_INPUT_HASH_GONE 1");
        CHECK_THROWS_WITH(load_controller_for(small, dir.string()),
                          Catch::Contains("rs_mpc_config.h states no input hash"));
        fs::remove_all(dir);
    }
    SECTION("100 kB of garbage with terminal escapes, in any of the header's string macros") {
        std::string junk = "\x1b]0;owned\x07\x1b[2J";
        while (junk.size() < 100000) junk += "\x01\x7f junk \x1b[31m";
        for (const std::string macro : {"INPUT_HASH", "FORMULATION_HASH", "FORMULATION_FILE", "REAL"}) {
            const fs::path dir = edited("tools_junk", macro, "#define RS_MPC_" + macro + " \"" + junk + "\"");
            const std::string m = refusal([&] { load_controller_for(small, dir.string()); });
            INFO(macro << ": " << m.substr(0, 300));
            CHECK_THAT(m, Catch::Contains("rs_mpc_config.h states"));
            CHECK(m.size() < 600);  // a line of text, not the file's bytes
            CHECK(printable(m));
            fs::remove_all(dir);
        }
    }
}

TEST_CASE("load_controller_for: a hostile or incomplete directory is an InputError naming it, never a hang or a crash",
          "[tools]") {
    const LoadedProblem small = load_problem(rig_small);
    const auto copy = [](const std::string& name) {
        return test::tampered_copy_of(own_controller(), name, "rs_mpc.h", [](const std::string& t) { return t; });
    };
    SECTION("no such directory") {
        const std::string dir = (empcc_test::scratch_dir() / "empcc_test_tools_nonexistent").string();
        CHECK_THROWS_WITH(load_controller_for(small, dir),
                          Catch::Contains(dir + ": cannot read the controller directory"));
    }
    SECTION("an empty directory") {
        const fs::path dir = empcc_test::scratch_dir() / "empcc_test_tools_empty";
        fs::create_directories(dir);
        CHECK_THROWS_WITH(load_controller_for(small, dir.string()),
                          Catch::Contains("expected one generated controller (<prefix>_mpc_config.h) or one family") &&
                              Catch::Contains("found 0 config headers"));
        fs::remove_all(dir);
    }
    SECTION("a file the manifest lists is missing") {
        const fs::path dir = copy("tools_missing");
        fs::remove(dir / "rs_mpc.c");
        CHECK_THROWS_WITH(load_controller_for(small, dir.string()),
                          Catch::Contains("rs_mpc.c (in empcc_manifest.txt) is missing"));
        fs::remove_all(dir);
    }
    SECTION("the problem file is gone") {
        const fs::path file = empcc_test::scratch_dir() / "empcc_test_tools_gone.json";
        CHECK_THROWS_WITH(load_controller_of(file.string(), own_controller().string(), "x"),
                          Catch::Contains(file.string() + ": cannot read"));
    }
    SECTION("a config header of 257 MB (sparse: no disk used), refused before it is hashed or compiled") {
        const fs::path dir = copy("tools_huge");
        const fs::path h = dir / "rs_mpc_config.h";
        fs::resize_file(h, 257u << 20);
        CHECK_THROWS_WITH(load_controller_for(small, dir.string()),
                          Catch::Contains("rs_mpc_config.h is larger than 256 MB"));
        fs::remove_all(dir);
    }
    SECTION("a config header that is a FIFO (a reader that opens it waits for a writer) or a link to a device") {
        const fs::path dir = copy("tools_fifo");
        const fs::path h = dir / "rs_mpc_config.h";
        fs::remove(h);
        REQUIRE(::mkfifo(h.c_str(), 0600) == 0);
        CHECK_THROWS_WITH(load_controller_for(small, dir.string()),
                          Catch::Contains("rs_mpc_config.h is not a regular file one can read"));
        fs::remove(h);
        fs::create_symlink("/dev/zero", h);
        CHECK_THROWS_WITH(load_controller_for(small, dir.string()),
                          Catch::Contains("rs_mpc_config.h is not a regular file one can read"));
        fs::remove_all(dir);
    }
}

TEST_CASE("load_controller_for: a reduced controller comes with the formulation its tables solve", "[tools]") {
    const LoadedProblem full = load_problem(rig_full);
    const TrustedController t = load_controller_for(full, reduced_controller().string());
    REQUIRE(t.formulation);
    CHECK(t.formulation->path == (reduced_controller() / "rr_formulation.json").string());
    CHECK(t.formulation->crane.mpc.velocity_steps == std::vector<int>{1, 2, 3, 4, 5});
    CHECK(&t.solved(full) == &*t.formulation);
    // The formulation's mpQP, not the full one's: one variable per block of moves.
    CHECK(t.formulation->mpqp.H.rows() == 2);
    CHECK(full.mpqp.H.rows() == 5);
    CHECK(t.controller.formulation_hash() == file_hash(rig_small));
}

TEST_CASE("load_controller_for: a formulation file edited, or not one of the file, is refused naming what differs",
          "[tools]") {
    const LoadedProblem full = load_problem(rig_full);
    const std::string longer_rope = with_rope(test::read_text(rig_small), "0.625");  // exact in binary, as printed
    SECTION("edited after generation (the manifest rewritten, the header's hash not)") {
        const fs::path dir = test::tampered_copy_of(reduced_controller(), "tools_form_edited", "rr_formulation.json",
                                                    [&](const std::string&) { return longer_rope; });
        CHECK_THROWS_WITH(load_controller_for(full, dir.string()),
                          Catch::Contains("rr_mpc_config.h states the formulation hash '" + file_hash(rig_small) +
                                          "', the manifest lists " + text_hash(longer_rope)));
        fs::remove_all(dir);
    }
    // The header's hash rewritten too: consistent, so judged by content.
    SECTION("another rope length: a field a reduced formulation keeps") {
        const fs::path dir = dressed_formulation("tools_form_rope", longer_rope);
        CHECK_THROWS_WITH(load_controller_for(full, dir.string()),
                          Catch::Contains("rr_formulation.json is not a reduced formulation of " + rig_full +
                                          ": crane.l = 0.625, the file's 0.5"));
        fs::remove_all(dir);
    }
    SECTION("not a crane file") {
        const fs::path dir = dressed_formulation("tools_form_junk", "{\"crane\": [1, 2\x1b[2J");
        const std::string m = refusal([&] { load_controller_for(full, dir.string()); });
        CHECK_THAT(m, Catch::Contains("rr_formulation.json"));
        CHECK(m.size() < 400);
        fs::remove_all(dir);
    }
    SECTION("the problem file is an mpQP file, not a crane") {
        const std::string di = std::string(EMPCC_SOURCE_DIR) + "/examples/double_integrator_mpqp.json";
        const fs::path dir = test::tampered_copy_of(
            reduced_controller(), "tools_form_mpqp", "rr_mpc_config.h",
            replace_define("RR_MPC_INPUT_HASH", "#define RR_MPC_INPUT_HASH \"" + file_hash(di) + "\""));
        CHECK_THROWS_WITH(
            load_controller_for(load_problem(di), dir.string()),
            Catch::Contains("the controller solves a reduced formulation of a crane file; " + di + " is not one"));
        fs::remove_all(dir);
    }
}

TEST_CASE("simulate: status bits named as the runtime defines them; counts shared by the controller's copies",
          "[tools]") {
    // ControllerStatus's bits (runtime_c/empcc_pwa.h) in the order status_name documents.
    const std::pair<int, const char*> bits[] = {{ControllerStatus::clamped, "CLAMPED: theta outside the box"},
                                                {ControllerStatus::no_region, "NO_REGION: no feasible MPC problem"},
                                                {ControllerStatus::nonfinite, "NONFINITE: NaN or Inf in theta"},
                                                {ControllerStatus::bad_table, "BAD_TABLE: corrupted tables"}};
    for (const auto& [status, name] : bits) {
        const int bit = static_cast<int>(std::log2(status));
        REQUIRE(status == 1 << bit);
        CHECK_THAT(status_name(bit), Catch::StartsWith(name));
    }
    CHECK(std::string(status_name(4)) == "unknown status bit");
    CHECK(std::string(status_name(-1)) == "unknown status bit");
    const CallCounts counts;
    const CallCounts copy = counts;  // as the explicit controller's loop holds it
    copy.count(ControllerStatus::ok);
    copy.count(ControllerStatus::clamped);
    copy.count(ControllerStatus::clamped | ControllerStatus::nonfinite);
    CHECK(counts.describe() ==
          std::string("2 of 3 calls returned a non-zero status (2 ") + status_name(0) + "; 1 " + status_name(2) + ")");
    CHECK(CallCounts().describe() == "0 of 0 calls returned a non-zero status");
}

namespace {

// The largest |u_a - u_b| over two runs' force samples.
double max_force_gap(const ScenarioRun& a, const ScenarioRun& b) {
    REQUIRE(a.trajectory.u.size() == b.trajectory.u.size());
    double gap = 0;
    for (std::size_t i = 0; i < a.trajectory.u.size(); ++i)
        gap = std::max(gap, std::abs(a.trajectory.u[i] - b.trajectory.u[i]));
    return gap;
}

std::vector<std::string> names(const Simulation& sim) {
    std::vector<std::string> n;
    for (const ScenarioRun& r : sim.runs) n.push_back(r.controller);
    return n;
}

double max_w1(const ScenarioRun& r) { return *std::max_element(r.trajectory.w1.begin(), r.trajectory.w1.end()); }

}  // namespace

// What the float tables promise per call (test_generated_c.cpp): |u0 - the exact law| <= 1e-4
// u_max. In the closed loop the two runs see slightly different states, but the loop is stable
// (it damps such a difference), so the same bound holds along the run: seen 5e-8 u_max here.
constexpr double float_tables = 1e-4;

TEST_CASE("run_simulation: the explicit controller in the loop follows the online MPC of its file", "[tools]") {
    const SimulationSetup setup = prepare_simulation({rig_small, "", "", {"mpc", "explicit", "zv"}, 2});
    const Simulation sim = run_simulation(setup, own_controller().string(), "own");
    REQUIRE(names(sim) == std::vector<std::string>{"mpc", "explicit", "zv"});
    REQUIRE(sim.native);
    CHECK(sim.native->prefix() == "rs");
    CHECK_FALSE(sim.reduced);
    // The paper's jog (15 s) at Ts = 20 ms: 750 calls, every one inside the box (at alpha = 0.12
    // m/s the cart stays far from the box's 0.5 m/s), so the online MPC, which has no box, and
    // the explicit controller solve the same problems.
    CHECK(*sim.counts.calls == 750);
    CHECK(*sim.counts.flagged == 0);
    const ScenarioRun &mpc = sim.runs[0], &ex = sim.runs[1];
    CHECK(max_w1(ex) == setup.alpha.alpha);
    CHECK(max_w1(mpc) == setup.alpha.alpha);
    const double gap = max_force_gap(mpc, ex);
    INFO("max |u_explicit - u_online| = " << gap << " N");
    CHECK(gap <= float_tables * setup.problem.limits.u_max);
    CHECK(ex.metrics.max_abs_u <= setup.problem.limits.u_max);
}

TEST_CASE("run_simulation: a reduced controller runs at its own alpha beside the online MPC of its formulation",
          "[tools]") {
    const SimulationSetup setup = prepare_simulation({rig_full, "", "", {"mpc", "explicit"}, 2});
    const Simulation sim = run_simulation(setup, reduced_controller().string(), "reduced");
    REQUIRE(names(sim) == std::vector<std::string>{"mpc", "mpc_reduced", "explicit"});
    REQUIRE(sim.reduced);
    const CraneProblem small = load_crane_problem(rig_small);
    CHECK(sim.reduced->alpha == solve_alpha(release_problem(small), small.dx_max).alpha);
    // Two blocks of moves give another alpha (by 1e-5 relative: enough for == to tell them apart).
    REQUIRE(sim.reduced->alpha != setup.alpha.alpha);
    CHECK(max_w1(sim.runs[0]) == setup.alpha.alpha);
    CHECK(max_w1(sim.runs[1]) == sim.reduced->alpha);
    CHECK(max_w1(sim.runs[2]) == sim.reduced->alpha);
    CHECK(*sim.counts.flagged == 0);
    const double own = max_force_gap(sim.runs[1], sim.runs[2]), to_full = max_force_gap(sim.runs[0], sim.runs[2]);
    INFO("max |u_explicit - u_mpc_reduced| = " << own << " N, to the full MPC " << to_full << " N");
    const double u_max = setup.problem.limits.u_max;
    CHECK(own <= float_tables * u_max);
    // The full MPC is another controller (seen 2e-3 u_max away): mpc_reduced is the right reference.
    CHECK(to_full > 10 * float_tables * u_max);
}

TEST_CASE("run_simulation: a controller of another file is refused, named as the caller names it", "[tools]") {
    const SimulationSetup setup = prepare_simulation({rig_full, "", "", {"explicit"}, 2});
    CHECK_THROWS_WITH(run_simulation(setup, own_controller().string(), "--explicit here"),
                      Catch::StartsWith("--explicit here: the controller was generated from another file"));
    // A reduced controller's formulation that is not one of the file: named the same way.
    const fs::path dir = dressed_formulation("tools_sim_rope", with_rope(test::read_text(rig_small), "0.625"));
    CHECK_THROWS_WITH(run_simulation(setup, dir.string(), "--explicit there"),
                      Catch::StartsWith("--explicit there: " + (dir / "rr_formulation.json").string() +
                                        " is not a reduced formulation of " + rig_full));
    fs::remove_all(dir);
}

TEST_CASE("run_simulation: the plant file is the one simulated, the controllers stay the file's", "[tools]") {
    const fs::path plant = empcc_test::scratch_dir() / "empcc_test_tools_long_rope.json";
    std::ofstream(plant) << with_rope(test::read_text(rig_small), "0.7");
    const SimulationSetup nominal = prepare_simulation({rig_small, "", "", {"zv"}, 2});
    const SimulationSetup other = prepare_simulation({rig_small, plant.string(), "", {"zv"}, 2});
    CHECK(other.plant_problem.crane.l == 0.7);
    CHECK(other.problem.crane.l == 0.5);
    const Simulation a = run_simulation(nominal, "", "-"), b = run_simulation(other, "", "-");
    // ZV shaping is designed on the file's rope: on its own plant it cancels the sway (what is
    // left comes from the nonlinear terms; seen 2e-6 rad), on a 0.7 m rope the pendulum's
    // frequency is sqrt(0.5 / 0.7) = 0.85 of the design's and about a quarter of the unshaped
    // sway is left (|cos(pi/2 0.85)| = 0.23; seen 7e-3 rad, 4,500 times the nominal).
    const double zv_nominal = a.runs[0].metrics.residual_sway, zv_other = b.runs[0].metrics.residual_sway;
    INFO("ZV residual sway: nominal " << zv_nominal << " rad, l = 0.7 m " << zv_other << " rad");
    CHECK(zv_other > 100 * zv_nominal);
    fs::remove(plant);
    CHECK_THROWS_WITH(
        prepare_simulation(
            {rig_small, std::string(EMPCC_SOURCE_DIR) + "/examples/double_integrator_mpqp.json", "", {"zv"}, 2}),
        Catch::Contains("double_integrator_mpqp.json: --plant must be a crane file"));
}

TEST_CASE("run_simulation: a swing from outside the box is answered CLAMPED and counted", "[tools]") {
    // The box holds sway angles within 0.3 rad; the load starts at 0.45 rad.
    const fs::path script = empcc_test::scratch_dir() / "empcc_test_tools_swing.json";
    std::ofstream(script) << R"({"t_end": 5, "initial_sway": 0.45, "events": [{"t": 1, "button": "forward"}]})";
    const SimulationSetup setup = prepare_simulation({rig_small, "", script.string(), {"explicit"}, 2});
    REQUIRE(setup.script.initial_sway == 0.45);
    const Simulation sim = run_simulation(setup, own_controller().string(), "own");
    INFO(sim.counts.describe());
    CHECK(*sim.counts.calls == 250);  // 5 s at 20 ms
    CHECK((*sim.counts.by_bit)[0] > 0);
    CHECK_THAT(sim.counts.describe(),
               Catch::Contains("(" + std::to_string((*sim.counts.by_bit)[0].load()) + " " + status_name(0) + ")"));
    fs::remove(script);
}
