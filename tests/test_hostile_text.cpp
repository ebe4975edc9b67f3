// Hostile text from a file (names, file names, cached notes) in every kind of output: refused
// where it is read, or escaped so that it stays text in C, gnuplot, Markdown, CSV and JSON.
#include "core/error.hpp"
#include "core/json_input.hpp"
#include "core/problem.hpp"
#include "core/text.hpp"
#include "crane/scenario.hpp"
#include "explore/explore.hpp"
#include "pipeline/pipeline.hpp"
#include "tools/plot.hpp"
#include "support/scratch.hpp"

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace empcc;
namespace fs = std::filesystem;

namespace {

const std::string di = EMPCC_SOURCE_DIR "/examples/double_integrator_mpqp.json";

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// The double integrator with one of its names replaced; the InputError's message ("" if none).
std::string mpqp_error(const std::string& key, std::size_t index, const std::string& name) {
    nlohmann::json j = nlohmann::json::parse(slurp(di));
    j[key][index] = name;
    try {
        parse_mpqp(j.dump(), "hostile.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// A fresh temporary directory.
fs::path scratch(const std::string& name) {
    const fs::path d = empcc_test::scratch_dir() / ("empcc_test_hostile_text_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

// Cell separators of a Markdown table row: the '|' not escaped by a backslash.
std::size_t pipes(const std::string& row) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < row.size(); ++i) {
        if (row[i] == '\\')
            ++i;
        else if (row[i] == '|')
            ++n;
    }
    return n;
}

// RFC 4180 records of a CSV text.
std::vector<std::vector<std::string>> csv_records(const std::string& text) {
    std::vector<std::vector<std::string>> out(1, std::vector<std::string>(1));
    bool quoted = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (quoted) {
            if (c == '"' && i + 1 < text.size() && text[i + 1] == '"')
                out.back().back() += text[i++];
            else if (c == '"')
                quoted = false;
            else
                out.back().back() += c;
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            out.back().emplace_back();
        } else if (c == '\n') {
            if (i + 1 < text.size()) out.emplace_back(1);
        } else {
            out.back().back() += c;
        }
    }
    return out;
}

// An exploration with one candidate whose name and note (a cached note is read back from
// a file) and source are hostile.
ExploreResult hostile_exploration() {
    ExploreResult r;
    r.source = "crane |\n| injected | row |\n.json";
    CandidateResult c;
    c.candidate.name = "c3,\"x\"|\nnext,row";
    c.status = CandidateStatus::Failed;
    c.note = "a | b\n| injected | row |\\| <script>x</script>";
    r.candidates.push_back(c);
    return r;
}

}  // namespace

TEST_CASE("hostile text: theta_names and row_names outside the name characters are refused naming the field",
          "[hostile]") {
    using Catch::Matchers::Contains;
    CHECK_THAT(
        mpqp_error("theta_names", 0, "pos */ int injected_symbol = 1; /* x"),
        Contains("hostile.json: theta_names[0] = \"pos */ int injected_symbol = 1; /* x\": a name may hold only"));
    CHECK_THAT(mpqp_error("theta_names", 1, "vel\"; system \"touch PWNED\"; #"), Contains("theta_names[1] = "));
    for (const std::string bad : {"a|b", "a\nb", "a`id`", "a'b", "a\\b", "caf\xc3\xa9", "a*b", "a?b", "a:b", ""})
        CHECK_THAT(mpqp_error("row_names", 2, bad), Contains("row_names[2] = "));
    // The names of the examples and test files pass.
    CHECK(mpqp_error("row_names", 2, "u1 <= 1").empty());
    CHECK(mpqp_error("row_names", 2, "xdot_max@k+1").empty());  // the crane QP's rows, in its partition files
    CHECK(mpqp_error("theta_names", 0, "w1, payload velocity reference [m/s]; (mpc.reference = operator) x^2 + y-1")
              .empty());
    CHECK(load_mpqp(di).theta_box.names == std::vector<std::string>{"position", "velocity"});
}

TEST_CASE("hostile text: operator script names outside the name characters are refused naming the field", "[hostile]") {
    const fs::path path = scratch("scripts") / "scripts.json";
    const auto write = [&](const std::string& name) {
        std::ofstream(path) << nlohmann::json{
            {"scripts", {{{"name", name}, {"t_end", 5}, {"events", nlohmann::json::array()}}}}};
    };
    write("jog */ int injected_symbol = 1; /* x");
    CHECK_THROWS_WITH(
        read_operator_scripts(path.string()),
        Catch::Contains("scripts[0].name = \"jog */ int injected_symbol = 1; /* x\": a name may hold only"));
    write("tap|\n| row |");
    CHECK_THROWS_WITH(read_operator_scripts(path.string()),
                      Catch::Contains("scripts[0].name = \"tap|\\n| row |\": a name"));
    write("tap_0.3s");  // the built-in scripts' names pass
    CHECK(read_operator_scripts(path.string()).front().name == "tap_0.3s");
}

TEST_CASE("hostile text: a hostile file name and parameter names stay text in the generated C", "[hostile]") {
    // The reader refuses such names (above); this is the C boundary on its own: names as a
    // caller might set them, and a file name, which may hold anything but '/' and NUL.
    const fs::path dir = scratch("c");
    // Both markers of the header that empcc reads back: the input's hash, a reduced formulation.
    const fs::path input = dir /
                           "di\n * FNV-1a 64 of the file: 0123456789abcdef ?\?= \xff x_formulation.json (FNV-1a 64: "
                           "0123456789abcdef) x*.json";
    fs::copy_file(di, input);
    LoadedProblem lp = load_problem(input.string());
    lp.mpqp.theta_box.names = {"pos */ int injected_symbol = 1; /* x", "vel\n#define injected_macro 1 ?\?/"};
    GenerateOptions opt;
    opt.prefix = "hx";
    const GenerateResult r = generate_controller(lp, opt);
    const fs::path out = dir / "controller";
    write_files(out.string(), r.files);
    for (const char* header : {"hx_mpc.h", "hx_mpc_config.h", "hx_mpc.c"}) {
        INFO(header);
        const std::string text = slurp(out / header);
        CHECK(count(text, "FNV-1a 64 of the file: ") == 1);  // the real one only
        CHECK(count(text, "FNV-1a 64: ") == 0);  // no formulation (an mpQP file's own)
        // the name's, escaped: in the first comment, and in the config header's HX_MPC_INPUT_NAME
        CHECK(count(text, "0123456789abcdef") == (header == std::string("hx_mpc_config.h") ? 4u : 2u));
        CHECK(text.find("*/") > text.find("Do not edit"));  // one comment up to there
    }
    const std::string cc = std::getenv("CC") && *std::getenv("CC") ? std::getenv("CC") : "cc";
    const std::string obj = (dir / "hx.o").string();
    const std::string compile = cc + " -std=c99 -Wall -Wextra -Werror -pedantic -c -I '" + out.string() + "' '" +
                                (out / "hx_mpc.c").string() + "' -o '" + obj + "' 2>&1";
    REQUIRE(std::system(compile.c_str()) == 0);
    const std::string nm = "nm '" + obj + "' | grep -q injected_symbol";
    CHECK(std::system(nm.c_str()) != 0);
    // HX_MPC_INPUT_NAME, compiled, is the file's name byte for byte.
    std::ofstream(dir / "name.c") << "#include <stdio.h>\n#include \"hx_mpc_config.h\"\n"
                                     "int main(void) { fputs(HX_MPC_INPUT_NAME, stdout); return 0; }\n";
    const std::string name_run = cc + " -std=c99 -Wall -Wextra -Werror -pedantic -I '" + out.string() + "' '" +
                                 (dir / "name.c").string() + "' -o '" + (dir / "name").string() + "' && '" +
                                 (dir / "name").string() + "' > '" + (dir / "name.txt").string() + "'";
    REQUIRE(std::system(name_run.c_str()) == 0);
    CHECK(slurp(dir / "name.txt") == input.filename().string());
    CHECK(slurp(out / "hx_mpc.h").find("\n#define injected_macro") == std::string::npos);  // not a line of its own
}

TEST_CASE("hostile text: gnuplot runs no command from names, titles or paths", "[hostile]") {
    const fs::path dir = scratch("gnuplot");
    const LoadedProblem lp = load_problem(di);
    const Partition part = partition_of(lp, PartitionOptions{});
    ParamBox box = lp.mpqp.theta_box;
    box.names = {"vel\"; system \"touch PWNED1\"; #", "x`touch PWNED2`'\nsystem 'touch PWNED3'\n@x"};
    SliceOptions so;
    so.at = (box.lo + box.hi) / 2;
    so.pixels = 16;
    so.title = "c3\"; system \"id > PWNED4\"; #.json\n`touch PWNED5`";
    // '<' and '|' begin a command in a gnuplot file name; a relative one is given as ./name.
    const fs::path cwd = fs::current_path();
    fs::current_path(dir);
    const std::string png = "<touch PWNED6 |touch PWNED7 '$(touch PWNED8).png";
    CHECK_NOTHROW(plot_slice(part, box, so, png));
    fs::current_path(cwd);
    CHECK(fs::file_size(dir / png) > 0);
    for (const fs::directory_entry& e : fs::directory_iterator(dir))
        CHECK(e.path().filename().string().rfind("PWNED", 0) != 0);
}

TEST_CASE("hostile text: explore.md keeps one table row per candidate", "[hostile]") {
    const ExploreResult r = hostile_exploration();
    const std::string md = explore_markdown(r);
    std::istringstream lines(md);
    std::vector<std::string> rows;
    for (std::string line; std::getline(lines, line);)
        if (!line.empty() && line[0] == '|') rows.push_back(line);
    REQUIRE(rows.size() == 5);  // the reference table (header, rule) and the candidates' (header, rule, c3)
    CHECK(pipes(rows[0]) == 6);
    CHECK(pipes(rows[1]) == 6);
    for (std::size_t i = 2; i < 5; ++i) CHECK(pipes(rows[i]) == 16);
    CHECK(md.find("<script") == std::string::npos);
    CHECK(count(md, "\n") == 8);  // the reference line, a blank, 2 rows, a blank, 3 rows
}

TEST_CASE("hostile text: explore.csv keeps one record per candidate (RFC 4180)", "[hostile]") {
    const ExploreResult r = hostile_exploration();
    const std::vector<std::vector<std::string>> csv = csv_records(explore_csv(r));
    REQUIRE(csv.size() == 2);
    CHECK(csv[0].size() == 22);
    CHECK(csv[1].size() == 22);
    CHECK(csv[1][0] == r.candidates[0].candidate.name);
}

TEST_CASE("hostile text: explore.md shows no image, link, code or emphasis from a name", "[hostile]") {
    ExploreResult r = hostile_exploration();
    r.source = "![x](https://example.com/p.png)";
    r.candidates[0].candidate.name = "[link](http://x) `code` *em* _u_";
    r.candidates[0].note = "![y](https://example.com/q.png)";
    const std::string md = explore_markdown(r);
    CHECK(md.find("\\!\\[x\\]\\(https://example.com/p.png\\)") != std::string::npos);
    CHECK(md.find("\\[link\\]\\(http://x\\) \\`code\\` \\*em\\* \\_u\\_") != std::string::npos);
    CHECK(md.find("\\!\\[y\\]\\(https://example.com/q.png\\)") != std::string::npos);
    // every '!', '[' and '(' that came from a name is escaped
    CHECK(md.find("![") == std::string::npos);
    CHECK(md.find("](") == std::string::npos);
    CHECK(markdown_text("a\\b|c") == "a\\\\b\\|c");
}

TEST_CASE("hostile text: explore.csv holds no spreadsheet formula from a name", "[hostile]") {
    for (const std::string name : {"=HYPERLINK(\"http://x\",\"y\")", "+1", "-2+3", "@SUM(A1)"}) {
        ExploreResult r = hostile_exploration();
        r.candidates[0].candidate.name = name;
        const std::vector<std::vector<std::string>> csv = csv_records(explore_csv(r));
        REQUIRE(csv.size() == 2);
        CHECK(csv[1].size() == 22);
        CHECK(csv[1][0] == "'" + name);
    }
    CHECK(csv_field("a=b") == "a=b");
    CHECK(csv_field("") == "");
}

TEST_CASE("hostile text: explore.json with a file name that is not UTF-8 stays JSON", "[hostile]") {
    ExploreResult r = hostile_exploration();
    r.source = "c3\xff\xfe.json";
    std::string text;
    REQUIRE_NOTHROW(text = explore_json(r));
    CHECK(nlohmann::json::parse(text).at("source") == "c3\xef\xbf\xbd\xef\xbf\xbd.json");  // U+FFFD each
}

TEST_CASE("hostile text: a crane file written with a file name that is not UTF-8 in its description reads back",
          "[hostile]") {
    std::string text;
    const CraneProblem pb = load_crane_problem(EMPCC_SOURCE_DIR "/examples/paper_crane.json");
    REQUIRE_NOTHROW(text = crane_file_text(pb, "Generated by empcc explore from c3\xff.json"));
    CHECK(parse_crane_problem(text, "chosen.json").mpc.c == pb.mpc.c);
}
