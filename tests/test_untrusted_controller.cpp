// A controller directory is untrusted input: copies of the generated tf controller edited as an
// attacker would (code that runs at load, library calls, system calls, symbols that interpose
// on the host's, an incomplete manifest, an edited safe output), each with its manifest
// rewritten to match. None may run code in empcc or pass verify.
#include "core/error.hpp"
#include "crane/qp.hpp"
#include "engine/sampled_check.hpp"
#include "pipeline/pipeline.hpp"
#include "reference/reference_qp.hpp"
#include "tools/controller_dir.hpp"
#include "tools/native.hpp"
#include "tools/verify.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include "support/controllers.hpp"
#include "support/scratch.hpp"

using namespace empcc;
namespace fs = std::filesystem;

namespace {

// The sentinel an attack would create; it must never appear.
fs::path sentinel() { return empcc_test::scratch_dir() / "empcc_test_PWNED"; }

// tf_mpc.c with `code` appended.
fs::path appended(const std::string& name, const std::string& code) {
    return test::tampered_copy("tf", name, "tf_mpc.c", [&](const std::string& t) { return t + "\n" + code + "\n"; });
}

// tf_mpc.c with `code` run first in tf_mpc_eval (helpers may be declared before it in `decl`).
fs::path in_eval(const std::string& name, const std::string& decl, const std::string& code) {
    return test::tampered_copy("tf", name, "tf_mpc.c", [&](std::string t) {
        const std::size_t f = t.find("int tf_mpc_eval(");
        REQUIRE(f != std::string::npos);
        t.insert(t.find('{', f) + 1, "\n    " + code + "\n");
        return t.insert(f, decl + "\n");
    });
}

void require_refused(const fs::path& dir, const std::string& why) {
    fs::remove(sentinel());
    CHECK_THROWS_WITH(NativeController::load(dir.string()), Catch::Contains(why));
    CHECK_FALSE(fs::exists(sentinel()));
    fs::remove_all(dir);
}

LoadedProblem double_integrator() {
    return load_problem(std::string(EMPCC_SOURCE_DIR) + "/examples/double_integrator_mpqp.json");
}

const std::string path_literal() { return "\"" + sentinel().string() + "\""; }

}  // namespace

TEST_CASE("a controller directory cannot make empcc run code", "[untrusted]") {
    SECTION("a constructor calling system()") {
        require_refused(appended("ctor",
                                 "int system(const char *);\n__attribute__((constructor)) static void pwn(void) { "
                                 "system(\"touch " +
                                     sentinel().string() + "\"); }"),
                        "a section .init_array (code run at load or exit");
    }
    SECTION("a library call in the control law") {
        require_refused(
            in_eval("libcall", "int system(const char *);", "system(\"touch " + sentinel().string() + "\");"),
            "an undefined symbol system (the emitted C needs no library function)");
    }
    SECTION("a definition of a function the sandbox itself calls (interposition)") {
        require_refused(
            appended("interpose",
                     "long write(int fd, const void *p, unsigned long n) { (void)fd; (void)p; return (long)n; }"),
            "a global symbol write (the emitted C defines tf_mpc_eval only)");
    }
    SECTION("a global of the prefix that the emitted C does not define") {
        require_refused(appended("extra", "int tf_extra(void) { return 1; }"), "a global symbol tf_extra");
    }
    SECTION("a section the emitted C does not compile to (LTO bytecode, loader tables)") {
        require_refused(
            appended("lto", "__attribute__((section(\".gnu.lto_main\"), used)) static const char tf_ir[] = \"x\";"),
            "a section .gnu.lto_main");
        require_refused(
            appended("plt", "__attribute__((section(\".rela.plt\"), used)) static const char tf_rel[24] = {0};"),
            "a section .rela.plt");
    }
    SECTION("an IFUNC resolver, which runs at load") {
        require_refused(
            appended("ifunc",
                     "static int tf_one(void) { return 1; }\nstatic void *tf_pick(void) { return (void *)tf_one; }\n"
                     "int tf_chosen(void) __attribute__((ifunc(\"tf_pick\")));"),
            "an IFUNC symbol tf_chosen (code run at load)");
    }
    SECTION("a system call made directly from the control law is stopped by the sandbox") {
        // creat(sentinel) without libc: x86-64 syscall 85; AArch64 openat(AT_FDCWD, ...) = 56.
        const std::string decl =
            "static long tf_sys(const char *p) {\n"
            "#if defined(__x86_64__)\n"
            "    long r; __asm__ volatile(\"syscall\" : \"=a\"(r) : \"a\"(85L), \"D\"(p), \"S\"(0644L) : \"rcx\", "
            "\"r11\", \"memory\"); return r;\n"
            "#elif defined(__aarch64__)\n"
            "    register long x8 __asm__(\"x8\") = 56; register long x0 __asm__(\"x0\") = -100; register long x1 "
            "__asm__(\"x1\") = (long)p;\n"
            "    register long x2 __asm__(\"x2\") = 0101; register long x3 __asm__(\"x3\") = 0644;\n"
            "    __asm__ volatile(\"svc #0\" : \"+r\"(x0) : \"r\"(x8), \"r\"(x1), \"r\"(x2), \"r\"(x3) : \"memory\"); "
            "return x0;\n"
            "#else\n"
            "#error \"no system call written for this host\"\n"
            "#endif\n"
            "}";
        const fs::path dir = in_eval("syscall", decl, "(void)tf_sys(" + path_literal() + ");");
        fs::remove(sentinel());
        const NativeController c = NativeController::load(dir.string());  // nothing ran yet
        double u0 = 0;
        CHECK_THROWS_WITH(c.eval(Eigen::Vector4d::Zero(), u0),
                          Catch::Contains("a system call that the sandbox forbids"));
        CHECK_FALSE(fs::exists(sentinel()));
        fs::remove_all(dir);
    }
    SECTION("the generated controller itself loads and answers") {
        const NativeController c = NativeController::load(test::generated("tf"));
        double u0 = 1;
        CHECK(c.eval(Eigen::Vector4d::Zero(), u0) == ControllerStatus::ok);
        CHECK(std::abs(u0) < 1e-6 * 150);  // the crane at rest with no reference: no force
    }
}

TEST_CASE("the manifest lists every file of the controller, and only those", "[untrusted]") {
    const auto manifest_edit = [](const std::string& name, const std::function<std::string(const std::string&)>& edit) {
        const fs::path dir = test::tampered_copy("tf", name, "tf_mpc.c", [](const std::string& t) { return t; });
        const std::string m = edit(test::read_text(dir / controller_manifest));
        std::ofstream(dir / controller_manifest) << m;
        return dir;
    };
    SECTION("cut to one line") {
        require_refused(
            manifest_edit("cut", [](const std::string& m) { return m.substr(m.rfind("  CMakeLists.txt") - 16); }),
            "empcc_manifest.txt does not list tf_mpc.h (every file of the controller must be listed)");
    }
    SECTION("a file outside the directory") {
        require_refused(
            manifest_edit("outside", [](const std::string& m) { return m + "0123456789abcdef  ../../etc/passwd\n"; }),
            "lists ../../etc/passwd, not a file of the controller tf");
    }
    SECTION("a line that is not a hash and a name") {
        require_refused(manifest_edit("garbage", [](const std::string& m) { return m + "zz tf_mpc.c extra\n"; }),
                        "is not '<16 hex digits>  <file name>'");
    }
    SECTION("a header planted in the directory is not compiled: only the listed files are") {
        const fs::path dir = manifest_edit("planted", [](const std::string& m) { return m; });
        std::ofstream(dir / "stdint.h") << "#error planted header\n";
        const NativeController c = NativeController::load(dir.string());
        double u0 = 1;
        CHECK(c.eval(Eigen::Vector4d::Zero(), u0) == ControllerStatus::ok);
        fs::remove_all(dir);
    }
    SECTION("a formulation hash stated without its file") {
        const fs::path dir = test::tampered_copy("tf", "formulation", "tf_mpc_config.h", [](std::string t) {
            const std::string key = "#define TF_MPC_FORMULATION_HASH \"\"";
            REQUIRE(t.find(key) != std::string::npos);
            return t.replace(t.find(key), key.size(), "#define TF_MPC_FORMULATION_HASH \"0123456789abcdef\"");
        });
        require_refused(dir,
                        "states the formulation hash '0123456789abcdef', the manifest lists no tf_formulation.json");
    }
}

TEST_CASE("a controller's prefix starts with a letter: no reserved names reach the sandbox", "[untrusted]") {
    // __libc_mpc_config.h would allow globals __libc_*, __libc_start_main among them.
    const fs::path dir = empcc_test::scratch_dir() / "empcc_test_reserved";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "__libc_mpc_config.h") << "\n";
    CHECK_THROWS_WITH(NativeController::load(dir.string()),
                      Catch::Contains("__libc_mpc_config.h: not a controller's name"));
    fs::remove_all(dir);
}

TEST_CASE("a header account line that could end its comment is not regenerated text", "[untrusted]") {
    const std::string marker = " * @m@", want = "/*\n" + marker + "\n */\nint x;\n";
    CHECK(same_but_comment("/*\n * one line\n * two\n */\nint x;\n", want, marker));
    CHECK_FALSE(
        same_but_comment("/*\n * a *\\\r/ int injected = 1; /*\n */\nint x;\n", want, marker));  // CR ends a line
    CHECK_FALSE(same_but_comment("/*\n * a *\\\n/ int injected = 1; /*\n */\nint x;\n", want, marker));  // splice
    CHECK_FALSE(
        same_but_comment("/*\n * a *?"
                         "?/\n/ int injected = 1; /*\n */\nint x;\n",
                         want, marker));  // trigraph
    CHECK_FALSE(same_but_comment("/*\n * a */ int injected = 1; /*\n */\nint x;\n", want, marker));
}

TEST_CASE("verify: a generic mpQP's tolerance comes from its laws, not from the controller", "[untrusted][verify]") {
    const LoadedProblem lp = double_integrator();
    const GenerateResult g = generate_controller(lp, GenerateOptions{});
    const fs::path dir = test::written(g.files, "umax");
    const std::string config = test::read_text(dir / "crane_mpc_config.h");
    const std::size_t at = config.find("#define CRANE_MPC_U_MAX ");
    REQUIRE(at != std::string::npos);
    std::string edited = config;
    edited.replace(at, config.find('\n', at) - at, "#define CRANE_MPC_U_MAX 1e30f");
    std::ofstream(dir / "crane_mpc_config.h") << edited;
    test::rewrite_manifest(dir);
    const NativeController c = NativeController::load(dir.string());
    CHECK(c.u_max() == Approx(1e30));
    VerifyOptions opt;
    opt.samples = 100;
    const VerifyReport r = verify_controller(lp.mpqp, nullptr, &g.partition, c, opt);
    CHECK(r.tol == Approx(1e-3 * g.info.u_max));  // the laws' range, 9.68 here
    fs::remove_all(dir);
}

TEST_CASE("the input hash comes from its #define line, not from text in a comment", "[untrusted]") {
    const NativeController good = NativeController::load(test::generated("tf"));
    // What a crane file named "x FNV-1a 64 of the file: <hash>.json" would put into the comment.
    const fs::path dir = test::tampered_copy("tf", "spoof", "tf_mpc_config.h", [](const std::string& t) {
        return "/* from x FNV-1a 64 of the file: 0123456789abcdef.json */\n" + t;
    });
    const NativeController c = NativeController::load(dir.string());
    CHECK(c.input_hash() == good.input_hash());
    CHECK(c.input_hash() != "0123456789abcdef");
    fs::remove_all(dir);
}

TEST_CASE("verify: an edited U_SAFE fails at NaN theta and where the QP is infeasible", "[untrusted][verify]") {
    const CraneProblem pb = load_crane_problem(EMPCC_GEN_CONFIG);
    const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    const fs::path dir = test::tampered_copy("tf", "usafe", "tf_mpc.c", [](std::string t) {
        const std::string key = ".u_safe = 0.0f";
        REQUIRE(t.find(key) != std::string::npos);
        return t.replace(t.find(key), key.size(), ".u_safe = 150.0f");
    });
    const NativeController c = NativeController::load(dir.string());
    double u0 = 0;
    CHECK(c.eval(Eigen::Vector4d(std::numeric_limits<double>::quiet_NaN(), 0, 0, 0), u0) ==
          ControllerStatus::nonfinite);
    CHECK(u0 == 150);  // what the edit does: full force on a NaN sensor reading
    VerifyOptions opt;
    opt.samples = 2000;
    const VerifyReport r = verify_controller(qp, &pb, nullptr, c, opt);
    CHECK_FALSE(r.passed());
    CHECK_THAT(
        r.overall.failure,
        Catch::Contains("theta is not finite, the controller returned status 4 and u0 = 150 (expected 4 and 0)"));
    // The generated one passes the same sets: NaN, Inf and far-out theta answered safely.
    const VerifyReport g = verify_controller(qp, &pb, nullptr, NativeController::load(test::generated("tf")), opt);
    CHECK(g.passed());
    fs::remove_all(dir);
}

TEST_CASE("verify: the controller regenerated byte for byte, a changed comment found", "[untrusted][verify]") {
    const LoadedProblem lp = double_integrator();
    const GenerateResult g = generate_controller(lp, GenerateOptions{});
    const fs::path dir = test::written(g.files, "regen");
    const Regeneration same = compare_with_regenerated(lp, g.partition, NativeController::load(dir.string()));
    CHECK(same.identical);
    CHECK(same.difference.empty());
    std::ofstream(dir / "crane_mpc.h", std::ios::app) << "/* */\n";
    test::rewrite_manifest(dir);
    const Regeneration edited = compare_with_regenerated(lp, g.partition, NativeController::load(dir.string()));
    CHECK_FALSE(edited.identical);
    CHECK_THAT(edited.difference, Catch::StartsWith("crane_mpc.h differs at line "));
    fs::remove_all(dir);
}

namespace {

// A WebAssembly module: the header, then sections (id, body).
std::string wasm_module(const std::vector<std::pair<int, std::string>>& sections) {
    std::string m("\0asm\1\0\0\0", 8);
    for (const auto& [id, body] : sections) {
        REQUIRE(body.size() < 128);  // one-byte LEB128 sizes
        m += static_cast<char>(id);
        m += static_cast<char>(body.size());
        m += body;
    }
    return m;
}

// An export section body: (name, kind) entries, each with index 0.
std::string exports(const std::vector<std::pair<std::string, int>>& entries) {
    std::string b(1, static_cast<char>(entries.size()));
    for (const auto& [name, kind] : entries) b += static_cast<char>(name.size()) + name + static_cast<char>(kind) + '\0';
    return b;
}

const std::set<std::string> console_exports = {"memory", "console_io", "console_eval", "console_alpha"};

}  // namespace

TEST_CASE("console: the controller's WebAssembly module imports nothing and exports only its interface",
          "[untrusted]") {
    const std::string good = exports({{"memory", 2}, {"console_io", 0}, {"console_eval", 0}, {"console_alpha", 0}});
    CHECK(wasm_problem(wasm_module({{7, good}}), console_exports).empty());
    CHECK(wasm_problem(wasm_module({{1, std::string("\0", 1)}, {7, good}, {10, std::string("\0", 1)}}),
                       console_exports)
              .empty());
    // an import (one function "env" "system"), even an empty-named one
    const std::string import = std::string("\1\3env\6system\0\0", 14);
    CHECK(wasm_problem(wasm_module({{2, import}, {7, good}}), console_exports) == "imports");
    CHECK(wasm_problem(wasm_module({{7, exports({{"memory", 2}, {"console_io", 0}, {"console_eval", 0},
                                                 {"console_alpha", 0}, {"system", 0}})}}),
                       console_exports) == "the export 'system'");
    CHECK(wasm_problem(wasm_module({{7, exports({{"memory", 2}, {"console_io", 0}, {"console_alpha", 0}})}}),
                       console_exports) == "no export 'console_eval'");
    CHECK(wasm_problem(wasm_module({{7, exports({{"memory", 2}, {"console_io", 0}, {"console_io", 0},
                                                 {"console_eval", 0}, {"console_alpha", 0}})}}),
                       console_exports) == "the export 'console_io' twice");
    std::string truncated = wasm_module({{7, good}});
    truncated.pop_back();
    CHECK(wasm_problem(truncated, console_exports) == "a section running past the end of the module");
    std::string long_name = wasm_module({{7, good}});
    long_name[11] = 100;  // the first name's length past its section
    CHECK(wasm_problem(long_name, console_exports) == "an export section running past its end");
    CHECK(wasm_problem("\0asm\2\0\0\0", console_exports) == "no WebAssembly version 1 header");
    CHECK(wasm_problem("", console_exports) == "no WebAssembly version 1 header");
}

TEST_CASE("console: a controller compiles to a module with nothing but its interface", "[untrusted]") {
    const NativeController c = NativeController::load(test::generated("tf"));
    const std::string m = wasm_controller(c, "tf");
    CHECK(wasm_problem(m, console_exports).empty());
    // A declaration the host links against nothing but the page would have to provide: refused
    // by the host object's check before any module is made.
    require_refused(appended("wasm_import", "__attribute__((import_name(\"system\"))) int empcc_x(void);\n"
                                            "int tf_use(void) { return empcc_x(); }"),
                    "refused");
}
