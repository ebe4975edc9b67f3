// Files on disk and inputs that used to crash: temporaries never written through a planted
// symlink, outputs claimed (no input inside, one run per directory), partition files whose
// fields are of the wrong type or out of double's reach, and GLPK failing inside an LP.
#include "core/error.hpp"
#include "core/files.hpp"
#include "core/hash.hpp"
#include "crane/qp.hpp"
#include "engine/sampled_check.hpp"
#include "engine/mpqp.hpp"
#include "engine/partition_io.hpp"
#include "numerics/lp.hpp"
#include "reference/reference_qp.hpp"
#include "support/problems.hpp"
#include "support/scratch.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

using namespace empcc;
using Catch::Contains;
namespace fs = std::filesystem;

namespace {

// A fresh directory of its own, removed at the end.
struct TempDir {
    fs::path path;
    TempDir() {
        std::string t = (empcc_test::scratch_dir() / "empcc-hostile-XXXXXX").string();
        REQUIRE(mkdtemp(t.data()) != nullptr);
        path = t;
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    std::string operator/(const std::string& name) const { return (path / name).string(); }
};

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

std::set<std::string> names_in(const fs::path& dir) {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
    return out;
}

// The empcc binary on a command line: its exit code, -1 if a signal ended it (a crash).
int run_empcc(const std::string& args, const std::string& log) {
    const int status = std::system((std::string(EMPCC_BINARY) + " " + args + " > '" + log + "' 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("a symlink planted at a temporary's name is not written through", "[hostile_files]") {
    TempDir dir;
    const std::string victim = dir / "victim.txt";
    std::ofstream(victim) << "keep";
    const MpQP qp = load_mpqp(test::example("double_integrator_mpqp.json"));
    const Partition part = solve_certified(qp, reference_oracle()).partition;
    // The names the writers used to take: the target's name plus ".tmp" or ".empcc-tmp".
    fs::create_symlink(victim, dir / "part.json.tmp");
    fs::create_symlink(victim, dir / "part.bin.tmp");
    fs::create_symlink(victim, dir / "metrics.md.empcc-tmp");
    write_partition(dir / "part.json", qp, part);
    write_partition(dir / "part.bin", qp, part);
    write_files(dir.path.string(), {{"metrics.md", "| table |\n"}});
    CHECK(slurp(victim) == "keep");
    CHECK(read_partition(dir / "part.json").partition.regions.size() == part.regions.size());
    CHECK(read_partition(dir / "part.bin").partition.regions.size() == part.regions.size());
    CHECK(slurp(dir / "metrics.md") == "| table |\n");
    // Nothing else left behind: the outputs, the victim and the planted links only.
    CHECK(names_in(dir.path) == std::set<std::string>{"victim.txt", "part.json.tmp", "part.bin.tmp",
                                                      "metrics.md.empcc-tmp", "part.json", "part.bin", "metrics.md"});
    // The output's mode is what a plain create gives under the umask, not mkstemp's 0600.
    const mode_t mask = umask(022);
    umask(mask);
    struct stat st {};
    REQUIRE(stat((dir / "metrics.md").c_str(), &st) == 0);
    CHECK((st.st_mode & 0777) == (0666 & ~mask));
}

TEST_CASE("the atomic writer: a temporary of its own, removed on failure; the system's reason named",
          "[hostile_files]") {
    TempDir dir;
    {
        AtomicFile f(dir / "a.txt");
        struct stat st {};
        REQUIRE(lstat(f.temp_path().c_str(), &st) == 0);
        CHECK(S_ISREG(st.st_mode));
        CHECK(is_temporary_name(fs::path(f.temp_path()).filename().string()));
        f.out() << "never committed";
    }
    CHECK(names_in(dir.path).empty());
    // A directory where the file goes: rename fails, and the message says why (it once said
    // "Success": the cleanup had overwritten the error).
    fs::create_directories(dir / "b.txt/inside");
    CHECK_THROWS_WITH(write_file(dir / "b.txt", "x"),
                      Contains("b.txt: cannot rename the written file into place (Is a directory)"));
    CHECK(names_in(dir.path) == std::set<std::string>{"b.txt"});
}

TEST_CASE("an output claim: no input inside it; one run per directory; nothing left when refused", "[hostile_files]") {
    TempDir dir;
    const std::string out = dir / "out", input = dir / "out/in.json", outside = dir / "in.json";
    fs::create_directories(out);
    std::ofstream(input) << "{}";
    std::ofstream(outside) << "{}";
    CHECK_THROWS_WITH(OutputClaim("-o", out, true, {outside, input}),
                      Contains("out/in.json: an input of this run lies in the output directory -o " + out));
    // Reached through a symlink from outside, or with the output named through one: still inside.
    fs::create_symlink(input, dir / "link.json");
    fs::create_directory_symlink(out, dir / "out_link");
    CHECK_THROWS_WITH(OutputClaim("-o", out, true, {dir / "link.json"}),
                      Contains("link.json: an input of this run lies"));
    CHECK_THROWS_WITH(OutputClaim("-o", dir / "out_link", true, {input}),
                      Contains("in.json: an input of this run lies"));
    // A file output: only the input itself is refused.
    CHECK_THROWS_WITH(OutputClaim("-o", outside, false, {outside}), Contains("-o " + outside + ": is the input"));
    CHECK_NOTHROW(OutputClaim("-o", dir / "p.json", false, {outside}));
    CHECK_NOTHROW(OutputClaim("-o", out, true, {outside, ""}));

    {
        const OutputClaim first("-o", out, true, {outside});
        CHECK_THROWS_WITH(OutputClaim("-o", out, true, {}),
                          Contains("-o " + out + ": another empcc run is writing into"));
        CHECK_THROWS_WITH(OutputClaim("-o", out + "/p.bin", false, {}),
                          Contains("another empcc run is writing into " + out));
        // The inputs of a live claim are never replaced, wherever the write goes.
        CHECK_THROWS_WITH(write_file(outside, "overwritten"),
                          Contains("in.json: is an input of this run: not replaced"));
        CHECK(slurp(outside) == "{}");
    }
    CHECK_NOTHROW(OutputClaim("-o", out, true, {}));
    write_file(outside, "now free");
    CHECK(slurp(outside) == "now free");

    // Directories made for a claim that wrote nothing are removed again; written ones stay.
    {
        const OutputClaim c("-o", dir / "new/deeper", true, {});
        CHECK(fs::is_directory(dir / "new/deeper"));
    }
    CHECK(!fs::exists(dir / "new"));
    {
        const OutputClaim c("-o", dir / "made/p.json", false, {});
        write_file(dir / "made/p.json", "x");
    }
    CHECK(slurp(dir / "made/p.json") == "x");
}

TEST_CASE("a symlink planted below a claimed output directory is not written through", "[hostile_files]") {
    TempDir dir;
    const std::string out = dir / "out", elsewhere = dir / "elsewhere";
    fs::create_directories(out);
    fs::create_directories(elsewhere);
    fs::create_directory_symlink(elsewhere, out + "/explore");
    fs::create_directories(out + "/real");
    fs::create_directory_symlink(elsewhere, out + "/real/cache");
    {
        const OutputClaim claim("-o", out, true, {});
        CHECK_THROWS_WITH(write_files(out + "/explore", {{"explore.md", "x"}}),
                          Contains(out + "/explore: is a symbolic link inside the output directory " + out));
        CHECK_THROWS_WITH(write_file(out + "/explore/chosen.json", "x"),
                          Contains(out + "/explore: is a symbolic link"));
        CHECK_THROWS_WITH(make_directories(out + "/real/cache/deeper"),
                          Contains(out + "/real/cache: is a symbolic link"));
        CHECK_THROWS_WITH(write_file(out + "/real/cache/entry.json", "x"),
                          Contains(out + "/real/cache: is a symbolic link"));
        // A claim inside the claimed directory (simulate's controller) is refused the same way.
        CHECK_THROWS_WITH(OutputClaim("-o", out + "/explore", true, {}),
                          Contains(out + "/explore: is a symbolic link"));
        CHECK_THROWS_WITH(OutputClaim("-o", out + "/explore/p.json", false, {}),
                          Contains(out + "/explore: is a symbolic link"));
        // Real directories below it are made and written as before.
        write_files(out + "/made/deeper", {{"a.txt", "a"}});
        CHECK(slurp(out + "/made/deeper/a.txt") == "a");
        {
            const OutputClaim inner("-o", out + "/controller", true, {});
            write_files(out + "/controller", {{"c.h", "c"}});
        }
        CHECK(slurp(out + "/controller/c.h") == "c");
    }
    CHECK(names_in(elsewhere).empty());
    // The claimed directory's own name may be a symlink: the user chose it.
    fs::create_directory_symlink(elsewhere, dir / "link_out");
    {
        const OutputClaim claim("-o", dir / "link_out", true, {});
        write_files(dir / "link_out", {{"m.md", "m"}});
    }
    CHECK(slurp(elsewhere + "/m.md") == "m");
}

TEST_CASE("partition files: a field of the wrong type or a number out of double's reach is an InputError naming it",
          "[hostile_files]") {
    TempDir dir;
    const std::string di = test::example("double_integrator_mpqp.json");
    const MpQP qp = load_mpqp(di);
    const Partition part = solve_certified(qp, reference_oracle()).partition;
    const std::string bin = dir / "p.bin";
    write_partition(bin, qp, part);
    // The binary's tolerances text with "agree" a string, the checksum recomputed as a writer
    // would: magic, u64 length + problem, u64 length + tolerances, the rest.
    const std::string file = slurp(bin), body = file.substr(0, file.size() - 8);
    std::uint64_t n1 = 0, n2 = 0;
    std::memcpy(&n1, &body[8], 8);
    std::memcpy(&n2, &body[16 + n1], 8);
    std::string tol = body.substr(24 + n1, n2);
    const std::size_t at = tol.find("\"agree\":");
    REQUIRE(at != std::string::npos);
    const std::size_t end = tol.find_first_of(",}", at);
    tol.replace(at, end - at, "\"agree\":\"x\"");
    const std::uint64_t n2x = tol.size();
    std::string edited =
        body.substr(0, 16 + n1) + std::string(reinterpret_cast<const char*>(&n2x), 8) + tol + body.substr(24 + n1 + n2);
    const std::uint64_t sum = bytes_hash(edited.data(), edited.size());
    std::ofstream(bin, std::ios::binary) << edited << std::string(reinterpret_cast<const char*>(&sum), 8);
    CHECK_THROWS_AS(read_partition(bin), InputError);
    CHECK_THROWS_WITH(read_partition(bin), Contains("p.bin: tolerances.agree = \"x\": number expected"));
    const std::string log = dir / "log.txt";
    CHECK(run_empcc("generate '" + di + "' --partition '" + bin + "' -o '" + (dir / "gen") + "' -q", log) == 2);
    CHECK_THAT(slurp(log), Contains("tolerances.agree = \"x\": number expected") && !Contains("internal error"));

    // One region cut to a single facet whose offset is scaled by 1e200 (finite): GLPK used to
    // abort on it (spychuzr.c: p != 0). The reader bounds every entry as problems are bounded.
    Partition cut = part;
    CriticalRegion& r = cut.regions[0];
    r.G = r.G.topRows(1).eval();
    r.w = (r.w.head(1) * 1e200).eval();
    r.source.resize(1);
    for (const std::string name : {"cut.json", "cut.bin"}) {
        write_partition(dir / name, qp, cut);
        CHECK_THROWS_WITH(
            read_partition(dir / name),
            Contains(name + ": partition file: region 0 has a number that is not finite or beyond 1e+150"));
        CHECK(run_empcc("generate '" + di + "' --partition '" + (dir / name) + "' -o '" + (dir / "gen") + "' -q",
                        log) == 2);
        CHECK_THAT(slurp(log), Contains("region 0 has a number that is not finite or beyond 1e+150"));
    }
    CHECK(!fs::exists(dir / "gen"));
}

TEST_CASE(
    "JSON partition files: an index out of 0..65535 or not an integer, tolerances not an object: InputError naming it",
    "[hostile_files]") {
    TempDir dir;
    const MpQP qp = load_mpqp(test::example("double_integrator_mpqp.json"));
    const Partition part = solve_certified(qp, reference_oracle()).partition;
    const std::string file = dir / "p.json";
    write_partition(file, qp, part);
    const nlohmann::json original = nlohmann::json::parse(slurp(file));
    // The file edited and its checksum recomputed, as a writer would.
    const auto edited = [&](const auto& edit) {
        nlohmann::json j = original;
        edit(j);
        j["checksum"] = text_hash(j.at("problem").dump() + j.at("tolerances").dump() + j.at("regions").dump());
        std::ofstream(file) << j.dump();
        return file;
    };
    std::size_t r = 0;  // a region with an active row and a facet
    while (original["regions"][r]["active"].empty() || original["regions"][r]["facet_source"].empty()) ++r;
    const std::string at = "p.json: partition file: regions[" + std::to_string(r) + "].";
    for (const nlohmann::json& bad :
         {nlohmann::json(-1), nlohmann::json(65538), nlohmann::json(2.7), nlohmann::json("0")}) {
        CHECK_THROWS_WITH(read_partition(edited([&](nlohmann::json& j) { j["regions"][r]["active"][0] = bad; })),
                          Contains(at + "active[0] = " + bad.dump() + ": an integer in 0..65535 expected"));
        CHECK_THROWS_WITH(
            read_partition(edited([&](nlohmann::json& j) { j["regions"][r]["facet_source"][0]["index"] = bad; })),
            Contains(at + "facet_source[0].index = " + bad.dump() + ": an integer in 0..65535 expected"));
    }
    CHECK_THROWS_WITH(read_partition(edited([&](nlohmann::json& j) { j["regions"][r]["active"] = 3; })),
                      Contains(at + "active = 3: array expected"));
    for (const nlohmann::json& bad : {nlohmann::json::array({1}), nlohmann::json(5)})
        CHECK_THROWS_WITH(read_partition(edited([&](nlohmann::json& j) { j["tolerances"] = bad; })),
                          Contains("p.json: tolerances = " + bad.dump() + ": object expected"));
    CHECK(read_partition(edited([](nlohmann::json&) {})).partition.regions.size() == part.regions.size());
}

TEST_CASE("GLPK failing inside an LP is a NumericalError (never an abort) and GLPK works afterwards",
          "[hostile_files]") {
    // A crane sampled at 1e-300 s (the file reader refuses it; built here past the reader): the
    // force's effect is 1e-300 and GLPK's dual simplex asserts (spychuzc.c: teta >= 0).
    CraneProblem pb = load_crane_problem(std::string(EMPCC_SOURCE_DIR) + "/tests/data/lab_rig.json");
    pb.mpc.Ts = 1e-300;
    const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    MpqpOptions mo;
    for (int threads : {1, 2}) {  // GLPK's environment is per thread: the hook too
        mo.threads = threads;
        CHECK_THROWS_WITH(solve_mpqp(qp, reference_oracle(), mo), Contains("GLPK failed inside an LP"));
    }
    // This thread's GLPK, freed after a failure, starts afresh: max x + y on the unit box cut by x + y <= 1.5.
    Eigen::MatrixXd G(1, 2);
    G << 1, 1;
    const Eigen::VectorXd w = Eigen::VectorXd::Constant(1, 1.5), c = Eigen::VectorXd::Ones(2);
    const lp::Bounds box{Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(2)};
    Eigen::VectorXd x;
    REQUIRE(lp::maximizer_guess(G, w, {0}, c, box, x));
    CHECK(x.sum() == Approx(1.5).margin(1e-9));  // GLPK's bound tolerance is 1e-10
}
