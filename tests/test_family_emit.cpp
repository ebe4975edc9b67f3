// A controller family (family/family_emit.hpp): three lab-rig controllers generated at rope lengths
// 0.4, 0.55 and 0.7 m in a fraction of a second each, emitted as a family, compiled with the
// strict flags of a firmware build, and loaded through the sandbox as one controller of
// (theta, l), against its members loaded on their own. Then the family's directory tampered
// with as an attacker would (manifest rewritten to match).
#include "core/error.hpp"
#include "core/text.hpp"
#include "family/family_emit.hpp"
#include "pipeline/pipeline.hpp"
#include "tools/native.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "support/controllers.hpp"
#include "support/scratch.hpp"

using namespace empcc;
namespace fs = std::filesystem;

namespace {

const std::string rig = std::string(EMPCC_SOURCE_DIR) + "/tests/data/lab_rig_c5_b2v5.json";
const std::vector<double> grid = {0.4, 0.55, 0.7};

struct Members {
    std::vector<FamilyMember> members;
    std::vector<NativeController> alone;  // each member's own directory, loaded
    GeneratedInfo info;  // member 0's
};

// The members, generated once: rig's crane with its rope at each grid length.
const Members& members() {
    static const Members m = [] {
        Members out;
        for (std::size_t k = 0; k < grid.size(); ++k) {
            CraneProblem pb = load_crane_problem(rig);
            pb.crane.l = grid[k];
            GenerateOptions go;
            go.tables = Tables::Tree;  // a family's members are trees
            go.prefix = "fam_l" + std::to_string(k);
            const GenerateResult g = generate_controller(crane_problem(rig, pb), go);
            out.members.push_back({grid[k], g.info.alpha, go.prefix, g.files, ""});
            out.alone.push_back(NativeController::load(test::written(g.files, "family_" + go.prefix).string()));
            if (k == 0) out.info = g.info;
        }
        return out;
    }();
    return m;
}

FamilyInfo family_info(Scheduling s) {
    const GeneratedInfo& g = members().info;
    FamilyInfo f;
    f.prefix = "fam";
    f.l_min = grid.front();
    f.l_max = grid.back();
    f.design_l = 0.5;
    f.scheduling = s;
    f.scheduling_why = "(a test family: no measurement)";
    if (s == Scheduling::Select) f.switch_points = {0.475, 0.625};
    if (s == Scheduling::Blend) f.horizon_notes = {"(a test note on l = 0.7 m)", "(and one on 0.8 m)"};
    f.Ts = g.Ts;
    f.u_min = g.u_min;
    f.u_max = g.u_max;
    f.u_safe = g.u_safe;
    f.input_name = g.input_name;
    f.input_hash = g.input_hash;
    return f;
}

// The family's directory as generate would write it, once per scheduling.
const fs::path& family_dir(Scheduling s) {
    static const fs::path select =
        test::written(emit_family(members().members, family_info(Scheduling::Select)), "family_select");
    static const fs::path blend =
        test::written(emit_family(members().members, family_info(Scheduling::Blend)), "family_blend");
    return s == Scheduling::Select ? select : blend;
}

const NativeController& family(Scheduling s) {
    static const NativeController select = NativeController::load(family_dir(Scheduling::Select).string());
    static const NativeController blend = NativeController::load(family_dir(Scheduling::Blend).string());
    return s == Scheduling::Select ? select : blend;
}

std::uint64_t bits(double x) {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

// theta of 4 entries over the family's box (and a little beyond), w1 a full or partial button.
std::vector<Eigen::VectorXd> thetas(std::size_t n) {
    const NativeController& f = family(Scheduling::Select);
    std::mt19937_64 rng(34);
    std::uniform_real_distribution<double> u(-0.1, 1.1);
    std::vector<Eigen::VectorXd> out;
    for (std::size_t i = 0; i < n; ++i) {
        Eigen::VectorXd t(4);
        for (int j = 0; j < 4; ++j) t(j) = f.box_lo()(j) + u(rng) * (f.box_hi()(j) - f.box_lo()(j));
        out.push_back(t);
    }
    return out;
}

Eigen::VectorXd with_rope(const Eigen::VectorXd& theta, double l) {
    Eigen::VectorXd t(5);
    t << theta, l;
    return t;
}

// The stored (float) rope length of member k.
double stored_l(std::size_t k) { return static_cast<double>(static_cast<float>(grid[k])); }

// Family and member k agree bit for bit at rope length l on every theta; status adds `extra`.
void check_member_at(const NativeController& f, std::size_t k, double l, int extra) {
    for (const Eigen::VectorXd& t : thetas(200)) {
        double uf = 0, um = 0;
        const int sf = f.eval(with_rope(t, l), uf), sm = members().alone[k].eval(t, um);
        INFO("member " << k << ", l = " << l << ", theta = " << t.transpose());
        CHECK(bits(uf) == bits(um));
        CHECK(sf == (sm | extra));
    }
}

// The status bits that make a member's u0 U_SAFE.
constexpr int no_law = ControllerStatus::no_region | ControllerStatus::nonfinite | ControllerStatus::bad_table;

// Sets CC for the scope: a compiler that always fails shows what was refused before compiling.
struct CompilerOverride {
    std::string old;
    bool had = false;
    explicit CompilerOverride(const char* cc) {
        if (const char* o = std::getenv("CC")) old = o, had = true;
        setenv("CC", cc, 1);
    }
    ~CompilerOverride() { had ? setenv("CC", old.c_str(), 1) : unsetenv("CC"); }
};

}  // namespace

TEST_CASE("emit_family: the family compiles with the firmware's strict flags, and its example runs", "[family]") {
    for (const Scheduling s : {Scheduling::Select, Scheduling::Blend}) {
        const fs::path dir = family_dir(s);
        std::vector<std::string> sources;
        for (const auto& e : fs::directory_iterator(dir))
            if (e.path().extension() == ".c") sources.push_back(e.path().string());
        REQUIRE(sources.size() == 5);  // the family's, 3 members', the example
        const std::string strict =
            " -std=c99 -Wall -Wextra -Werror -pedantic -Wconversion -Wdouble-promotion -Wshadow "
            "-ffp-contract=off -O2 -I " +
            dir.string();
        std::vector<std::string> compilers = {"gcc", "clang"};
        if (fs::exists("/usr/bin/arm-none-eabi-gcc"))
            compilers.push_back("arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16");
        for (const std::string& cc : compilers)
            for (const std::string& src : sources) {
                const std::string obj = (empcc_test::scratch_dir() / "family_unit.o").string();
                INFO(cc << " " << src);
                CHECK(std::system((cc + strict + " -c " + src + " -o " + obj).c_str()) == 0);
            }
        std::string all;
        for (const std::string& src : sources) all += " " + src;
        const std::string exe = (empcc_test::scratch_dir() / "family_example").string();
        REQUIRE(std::system(("gcc" + strict + all + " -o " + exe).c_str()) == 0);
        CHECK(std::system(exe.c_str()) == 0);
    }
}

TEST_CASE("emit_family: the same members give the same bytes", "[family]") {
    for (const Scheduling s : {Scheduling::Select, Scheduling::Blend}) {
        const std::vector<GeneratedFile> a = emit_family(members().members, family_info(s)),
                                         b = emit_family(members().members, family_info(s));
        REQUIRE(a.size() == b.size());
        for (std::size_t i = 0; i < a.size(); ++i) {
            CHECK(a[i].name == b[i].name);
            CHECK(a[i].text == b[i].text);
            CHECK(test::read_text(family_dir(s) / a[i].name) == a[i].text);
        }
        // The horizon notes (blend's test family has two) as one paragraph of the header.
        const std::string h = test::read_text(family_dir(s) / "fam_mpc.h");
        CHECK((h.find(" * Horizon: where the crane file's may be short") != std::string::npos) == (s == Scheduling::Blend));
        CHECK((h.find("(a test note on l = 0.7 m); (and one on 0.8 m)") != std::string::npos) ==
              (s == Scheduling::Blend));
    }
}

TEST_CASE("a select family: member k at l_k bit for bit, the hand-over at the switch points", "[family]") {
    const NativeController& f = family(Scheduling::Select);
    REQUIRE(f.family());
    REQUIRE(f.n_theta() == 5);
    CHECK(f.scheduling() == "select");
    REQUIRE(f.members().size() == 3);
    for (std::size_t k = 0; k < 3; ++k) {
        CHECK(f.members()[k].prefix == "fam_l" + std::to_string(k));
        CHECK(f.members()[k].l == stored_l(k));
        check_member_at(f, k, stored_l(k), 0);
    }
    const float s0 = 0.475f, s1 = 0.625f;
    check_member_at(f, 1, s0, 0);  // a switch point is the next member's
    check_member_at(f, 0, std::nextafter(s0, 0.0f), 0);
    check_member_at(f, 2, s1, 0);
    check_member_at(f, 1, std::nextafter(s1, 0.0f), 0);
    CHECK(f.alpha_at(stored_l(1)) == members().alone[1].alpha());
    CHECK(f.alpha_at(std::nextafter(s0, 0.0f)) == members().alone[0].alpha());
    CHECK(f.alpha_at(s1) == members().alone[2].alpha());
}

TEST_CASE("a family's rope length outside its range is clamped, NaN or Inf is U_SAFE", "[family]") {
    for (const Scheduling s : {Scheduling::Select, Scheduling::Blend}) {
        const NativeController& f = family(s);
        check_member_at(f, 0, 0.1, ControllerStatus::clamped);
        check_member_at(f, 2, 7.0, ControllerStatus::clamped);
        check_member_at(f, 2, 1e30, ControllerStatus::clamped);
        for (const double l :
             {std::nan(""), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
            double u0 = 1;
            CHECK(f.eval(with_rope(thetas(1)[0], l), u0) == ControllerStatus::nonfinite);
            CHECK(u0 == f.u_safe());
        }
        // alpha: the ends' beyond the range, the design length's for NaN
        CHECK(f.alpha_at(0.1) == members().alone[0].alpha());
        CHECK(f.alpha_at(9.0) == members().alone[2].alpha());
        CHECK(f.alpha_at(std::nan("")) == f.alpha_at(0.5));
        CHECK(f.alpha() == f.alpha_at(0.5));
    }
}

TEST_CASE("a blended family: member k at l_k bit for bit, the linear blend between", "[family]") {
    const NativeController& f = family(Scheduling::Blend);
    CHECK(f.scheduling() == "blend");
    for (std::size_t k = 0; k < 3; ++k) check_member_at(f, k, stored_l(k), 0);
    for (const double l : {0.41, 0.5, 0.549, 0.6, 0.699}) {
        const std::size_t k = l < stored_l(1) ? 0 : 1;
        const float lf = static_cast<float>(l), lk = static_cast<float>(grid[k]), lk1 = static_cast<float>(grid[k + 1]);
        const float s = (lf - lk) / (lk1 - lk);
        const float ak = static_cast<float>(members().alone[k].alpha()),
                    ak1 = static_cast<float>(members().alone[k + 1].alpha());
        const float a = ak + s * (ak1 - ak);
        CHECK(f.alpha_at(l) == static_cast<double>(a));
        for (const Eigen::VectorXd& t : thetas(200)) {
            Eigen::VectorXd tk = t, tk1 = t;
            tk(3) = static_cast<double>(static_cast<float>(t(3)) * (ak / a));
            tk1(3) = static_cast<double>(static_cast<float>(t(3)) * (ak1 / a));
            double uk = 0, uk1 = 0, u0 = 0;
            const int status = members().alone[k].eval(tk, uk) | members().alone[k + 1].eval(tk1, uk1);
            const float blend = static_cast<float>(uk) + s * (static_cast<float>(uk1) - static_cast<float>(uk));
            const double want = status & no_law ? f.u_safe() : std::min(f.u_max(), std::max(f.u_min(), double(blend)));
            INFO("l = " << l << ", theta = " << t.transpose());
            CHECK(f.eval(with_rope(t, l), u0) == status);
            CHECK(bits(u0) == bits(want));
        }
    }
}

TEST_CASE("emit_family refuses members that do not make a family", "[family]") {
    const std::vector<FamilyMember>& m = members().members;
    FamilyInfo q31 = family_info(Scheduling::Select);
    q31.real = Real::Q31;
    CHECK_THROWS_AS(emit_family(m, q31), InputError);
    CHECK_THROWS_WITH(emit_family(m, q31), Catch::Contains("--real q31"));
    std::vector<FamilyMember> renamed = m;
    renamed[1].prefix = "fam_l7";
    CHECK_THROWS_WITH(emit_family(renamed, family_info(Scheduling::Select)), Catch::Contains("not fam_l1"));
    std::vector<FamilyMember> other_runtime = m;
    for (GeneratedFile& f : other_runtime[2].files)
        if (f.name == "empcc_pwa.h") f.text += "\n";
    CHECK_THROWS_AS(emit_family(other_runtime, family_info(Scheduling::Select)), NumericalError);
    FamilyInfo outside = family_info(Scheduling::Select);
    outside.switch_points = {0.475, 0.75};
    CHECK_THROWS_WITH(emit_family(m, outside), Catch::Contains("switch point 1"));
    std::vector<FamilyMember> wrong_alpha = m;
    wrong_alpha[0].alpha *= 1.01;
    CHECK_THROWS_WITH(emit_family(wrong_alpha, family_info(Scheduling::Select)), Catch::Contains("FAM_L0_MPC_ALPHA"));
    std::vector<FamilyMember> two = {m[0], m[0]};
    two[1].prefix = "fam_l1";
    CHECK_THROWS(emit_family(two, family_info(Scheduling::Blend)));  // not increasing (and misnamed files)
}

TEST_CASE("a hostile family directory is refused, naming it and the value, before anything compiles", "[family]") {
    const fs::path source = family_dir(Scheduling::Select);
    const CompilerOverride no_compiler("false");
    const auto refused = [&](const std::string& name, const std::string& file,
                             const std::function<std::string(const std::string&)>& edit, const std::string& message) {
        const fs::path dir = test::tampered_copy_of(source, "family_" + name, file, edit);
        INFO(name);
        try {
            NativeController::load(dir.string());
            FAIL("loaded");
        } catch (const InputError& e) {
            CHECK_THAT(std::string(e.what()),
                       Catch::Contains(dir.string()) && Catch::Contains(message) && !Catch::Contains("compiling"));
        }
        fs::remove_all(dir);
    };
    const auto define = [](const std::string& macro, const std::string& value) {
        return [macro, value](std::string t) {
            const std::size_t at = t.find("#define " + macro + " ");
            REQUIRE(at != std::string::npos);
            return t.replace(at, t.find('\n', at) - at, "#define " + macro + " " + value);
        };
    };
    const std::string config = "fam_mpc_config.h";
    refused("other_file", config, define("FAM_MPC_FAMILY_MEMBERS", "\"fam_l0 fam_l1 other\""),
            "FAM_MPC_FAMILY_MEMBERS = 'fam_l0 fam_l1 other'");
    refused("misnamed", config, define("FAM_MPC_FAMILY_MEMBERS", "\"fam_l0 fam_l2 fam_l1\""),
            "are fam_l0 fam_l1 fam_l2");
    refused("huge_n", config, define("FAM_MPC_FAMILY_N", "100000"), "FAM_MPC_FAMILY_N = '100000'");
    refused("one", config, define("FAM_MPC_FAMILY_N", "1"), "FAM_MPC_FAMILY_N = '1'");
    refused("not_a_number", config, define("FAM_MPC_FAMILY_N", "3u"), "FAM_MPC_FAMILY_N = '3u'");
    refused("unordered", config, define("FAM_MPC_ROPE_LIST", "0.400000006f, 0.699999988f, 0.550000012f"),
            "FAM_MPC_ROPE_LIST = '0.4000000");
    refused("out_of_range", config, define("FAM_MPC_ROPE_LIST", "0.400000006f, 0.550000012f, 9.0f"),
            "FAM_MPC_ROPE_LIST");
    refused("switch", config, define("FAM_MPC_SWITCH_LIST", "0.3f, 0.625f"), "FAM_MPC_SWITCH_LIST = '0.3");
    refused("scheduling", config, define("FAM_MPC_SCHEDULING", "\"both\""), "must be select or blend");
    refused("alpha", config, define("FAM_MPC_ALPHA_LIST", "0.1f, -0.1f, 0.1f"), "FAM_MPC_ALPHA_LIST");
    refused("member_hash", "fam_l1_mpc_config.h", define("FAM_L1_MPC_INPUT_HASH", "\"0123456789abcdef\""),
            "fam_l1_mpc_config.h states the input hash 0123456789abcdef");
    refused(
        "unlisted", controller_manifest,
        [](std::string t) {
            const std::size_t at = t.find("  fam_l1_mpc.c\n");
            REQUIRE(at != std::string::npos);
            return t.erase(at - 16, 16 + 15);
        },
        "does not list fam_l1_mpc.c");
    refused(
        "extra", controller_manifest,
        [](std::string t) {
            std::ofstream(empcc_test::scratch_dir() / "empcc_test_family_extra" / "fam_l3_mpc.c") << "";
            return t + "0000000000000000  fam_l3_mpc.c\n";
        },
        "lists fam_l3_mpc.c, not a file of the controller fam");
}

TEST_CASE("a family's objects hold only the symbols the family emits", "[family]") {
    const fs::path source = family_dir(Scheduling::Select);
    const auto refused = [&](const std::string& name, const std::string& file, const std::string& code,
                             const std::string& message) {
        const fs::path dir =
            test::tampered_copy_of(source, "family_" + name, file, [&](const std::string& t) { return t + code; });
        INFO(name);
        CHECK_THROWS_WITH(NativeController::load(dir.string()), Catch::Contains(message));
        fs::remove_all(dir);
    };
    refused("family_global", "fam_mpc.c", "int fam_extra(void) { return 0; }\n",
            "a global symbol fam_extra (the emitted C defines fam_mpc_alpha, fam_mpc_eval only)");
    refused("member_global", "fam_l1_mpc.c", "int fam_l1_extra(void) { return 0; }\n",
            "a global symbol fam_l1_extra (the emitted C defines fam_l1_mpc_eval only)");
    refused("member_adapter", "fam_l1_mpc.c", "int empcc_host_n_theta(void) { return 5; }\n",
            "a global symbol empcc_host_n_theta");
    // a member may not call another (only the family's object calls members)
    const fs::path dir = test::tampered_copy_of(source, "family_member_calls", "fam_l0_mpc.c", [](std::string t) {
        const std::size_t at = t.find("return empcc_pwa_eval(");
        REQUIRE(at != std::string::npos);
        t.insert(at, "(void)fam_l1_mpc_eval(theta, u0);\n    ");
        return "int fam_l1_mpc_eval(const float *, float *);\n" + t;
    });
    CHECK_THROWS_WITH(NativeController::load(dir.string()), Catch::Contains("an undefined symbol fam_l1_mpc_eval"));
    fs::remove_all(dir);
}

TEST_CASE("a double family: strict C, and member k at l_k bit for bit", "[family]") {
    std::vector<FamilyMember> doubles;
    std::vector<NativeController> alone;
    for (std::size_t k = 0; k < grid.size(); ++k) {
        CraneProblem pb = load_crane_problem(rig);
        pb.crane.l = grid[k];
        GenerateOptions go;
        go.tables = Tables::Tree;
        go.prefix = "fam_l" + std::to_string(k);
        go.real = Real::Double;
        const GenerateResult g = generate_controller(crane_problem(rig, pb), go);
        doubles.push_back({grid[k], g.info.alpha, go.prefix, g.files, ""});
        alone.push_back(NativeController::load(test::written(g.files, "family_double_" + go.prefix).string()));
    }
    FamilyInfo info = family_info(Scheduling::Blend);
    info.real = Real::Double;
    const fs::path dir = test::written(emit_family(doubles, info), "family_double");
    CHECK(std::system(("gcc -std=c99 -Wall -Wextra -Werror -pedantic -Wconversion -Wdouble-promotion -Wshadow -c " +
                       (dir / "fam_mpc.c").string() + " -I " + dir.string() + " -o " +
                       (empcc_test::scratch_dir() / "family_double.o").string())
                          .c_str()) == 0);
    const NativeController f = NativeController::load(dir.string());
    CHECK(f.real() == "double");
    for (std::size_t k = 0; k < grid.size(); ++k) {
        CHECK(f.members()[k].l == grid[k]);
        for (const Eigen::VectorXd& t : thetas(50)) {
            double uf = 0, um = 0;
            CHECK(f.eval(with_rope(t, grid[k]), uf) == alone[k].eval(t, um));
            CHECK(bits(uf) == bits(um));
        }
    }
}
