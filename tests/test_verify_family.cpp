// empcc verify on a controller family: the lab-rig family (tests/data/lab_rig_hoist.json within
// 24000 bytes, written once by the empcc binary as a user gets it) verified member by member
// through the family at each member's rope length, the rope length as an input, and the closed
// loop between grid points; then copies of it tampered with as an attacker would (manifest and
// stated hashes rewritten to match), which verify must reject. One test case: the family takes
// ~45 s to generate, and each case of this file is a process of its own under ctest.
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/text.hpp"
#include "reference/reference_qp.hpp"
#include "tools/controller_trust.hpp"
#include "tools/verify.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include "support/controllers.hpp"
#include "support/scratch.hpp"

using namespace empcc;
namespace fs = std::filesystem;

namespace {

const std::string hoist_file = std::string(EMPCC_SOURCE_DIR) + "/tests/data/lab_rig_hoist.json";

// The empcc binary on a command line, its output in log: its exit code, -1 after a signal.
int run_empcc(const std::string& args, const fs::path& log) {
    const int status = std::system((std::string(EMPCC_BINARY) + " " + args + " > '" + log.string() + "' 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const fs::path& family_dir() {
    static const fs::path dir = [] {
        const fs::path d = empcc_test::scratch_dir() / "empcc_test_verify_family";
        fs::remove_all(d);
        const fs::path log = empcc_test::scratch_dir() / "verify_family_generate.txt";
        if (run_empcc("generate '" + hoist_file + "' -o '" + d.string() + "' --flash-budget 24000 -q", log) != 0)
            FAIL("empcc generate failed: " << test::read_text(log));
        return d;
    }();
    return dir;
}

const LoadedProblem& hoist_problem() {
    static const LoadedProblem lp = load_problem(hoist_file);
    return lp;
}

// Member k through the family against the problem its tables solve, as empcc verify runs it.
VerifyReport verify_member(const NativeController& family, std::size_t k) {
    const TrustedController t = trusted_member(family, k, hoist_problem());
    const LoadedProblem& lp = *t.formulation;
    const Partition part = solve_certified(lp.mpqp, reference_oracle()).partition;
    VerifyOptions vo;
    vo.samples = 2000;
    return verify_controller(lp.mpqp, &lp.crane, &part, t.controller, vo);
}

// A copy of the family with member k's formulation file passed through edit, its config
// header's formulation hash and the manifest rewritten to match.
fs::path with_formulation(std::size_t k, const std::string& name, const std::function<void(nlohmann::json&)>& edit) {
    const std::string m = "crane_l" + std::to_string(k);
    std::string formulation;
    const fs::path dir = test::tampered_copy_of(family_dir(), name, m + "_formulation.json", [&](const std::string& t) {
        nlohmann::json j = nlohmann::json::parse(t);
        edit(j);
        return formulation = j.dump(2);
    });
    const fs::path config = dir / (m + "_mpc_config.h");
    const std::regex stated("(" + prefix_guard(m) + "_MPC_FORMULATION_HASH \")[0-9a-f]{16}");
    const std::string text = std::regex_replace(test::read_text(config), stated, "$1" + text_hash(formulation));
    std::ofstream(config, std::ios::binary) << text;
    test::rewrite_manifest(dir);
    return dir;
}

// The family with u_c of member 1's first law raised by 0.1 N (ten times the float tolerance).
fs::path with_law_edited() {
    return test::tampered_copy_of(family_dir(), "verify_family_law", "crane_l1_mpc.c", [](const std::string& t) {
        const std::regex laws(R"((crane_l1_laws\[\d+\] = \{\s*(?:[^,]+,){4}\s*)([-0-9.e]+)f)");
        std::smatch m;
        REQUIRE(std::regex_search(t, m, laws));
        return std::string(m.prefix()) + m[1].str() + std::to_string(std::stod(m[2].str()) + 0.1) + "f" +
               std::string(m.suffix());
    });
}

std::string refusal(const fs::path& dir, std::size_t k) {
    try {
        trusted_member(NativeController::load(dir.string()), k, hoist_problem());
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST_CASE("verify on the lab-rig family: each member through the family, the rope, the closed loop",
          "[verify_family]") {
    const NativeController family = NativeController::load(family_dir().string());
    REQUIRE(family.family());
    REQUIRE(family.members().size() >= 2);

    SECTION("every member matches its formulation's QP at its rope length, the rope input is safe") {
        for (std::size_t k = 0; k < family.members().size(); ++k) {
            const VerifyReport r = verify_member(family, k);
            INFO("member " << k << ": " << (r.mismatches.empty() ? r.overall.failure : r.mismatches.front()));
            CHECK(r.passed());
            CHECK(r.overall.compared > 2000);
        }
        const std::size_t last = family.members().size() - 1;
        const TrustedController first = trusted_member(family, 0, hoist_problem()),
                                end = trusted_member(family, last, hoist_problem());
        VerifyOptions vo;
        vo.samples = 500;
        const VerifyReport rope =
            verify_rope_input(family, hoist_problem().crane, *first.formulation, *end.formulation, 1e-2, vo);
        INFO((rope.mismatches.empty() ? rope.overall.failure : rope.mismatches.front()));
        CHECK(rope.passed());
        CHECK(rope.overall.clamped == 1000);
    }
    SECTION("a member whose tables were edited fails, the others pass") {
        const NativeController edited = NativeController::load(with_law_edited().string());
        CHECK(verify_member(edited, 0).passed());
        const VerifyReport r = verify_member(edited, 1);
        CHECK_FALSE(r.passed());
        CHECK(r.overall.max_error > 0.05);
    }
    SECTION("a member formulation at another rope length is refused, naming the member and crane.l") {
        const fs::path dir = with_formulation(0, "verify_family_l", [](nlohmann::json& j) { j["crane"]["l"] = 0.31; });
        const std::string why = refusal(dir, 0);
        CHECK_THAT(why, Catch::Contains("member crane_l0") && Catch::Contains("crane.l = 0.31") &&
                            Catch::Contains("the family's rope length of this member 0.3"));
    }
    SECTION("a member formulation of another crane file is refused, naming the field") {
        const fs::path dir = with_formulation(1, "verify_family_mp", [](nlohmann::json& j) { j["crane"]["mp"] = 1.5; });
        const std::string why = refusal(dir, 1);
        CHECK_THAT(why, Catch::Contains("member crane_l1") && Catch::Contains("crane.mp = 1.5, the file's 1") &&
                            Catch::Contains("is not a reduced formulation of"));
        const fs::path hoist = with_formulation(0, "verify_family_hoist", [](nlohmann::json& j) { j.erase("hoist"); });
        CHECK_THAT(refusal(hoist, 0), Catch::Contains("hoist absent, the file's present"));
    }
    SECTION("empcc verify: passes, fails on edited tables (exit 3), refuses another rope length (exit 2)") {
        const fs::path log = empcc_test::scratch_dir() / "verify_family.txt";
        const std::string args = "verify '" + hoist_file + "' ";
        CHECK(run_empcc(args + "'" + family_dir().string() + "' --samples 2000 -q", log) == 0);
        const std::string out = test::read_text(log);
        CHECK_THAT(out, Catch::Contains("\nresult          passed\n") && Catch::Contains("member          crane_l1") &&
                            Catch::Contains("targets         met at all"));  // the closed loop between grid points
        // Each member's files are what generate makes of its formulation.
        CHECK_THAT(out, Catch::Contains("regenerated     identical") && !Catch::Contains("regenerated     differs"));
        CHECK(run_empcc(args + "'" + with_law_edited().string() + "' --samples 2000 -q", log) == 3);
        CHECK_THAT(test::read_text(log), Catch::Contains("does not match the online QPs of its members"));
        const fs::path l =
            with_formulation(0, "verify_family_cli_l", [](nlohmann::json& j) { j["crane"]["l"] = 0.31; });
        CHECK(run_empcc(args + "'" + l.string() + "' -q", log) == 2);
        CHECK_THAT(test::read_text(log), Catch::Contains("member crane_l0") && Catch::Contains("crane.l = 0.31"));
    }
}
