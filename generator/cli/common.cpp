#include "cli/common.hpp"

#include "core/error.hpp"
#include "core/files.hpp"
#include "explore/candidates.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <unistd.h>

namespace empcc::cli {

SolveProgressLine::SolveProgressLine(std::string label) : label_(std::move(label)), tty_(isatty(STDERR_FILENO)) {}

void SolveProgressLine::report(std::size_t regions, std::size_t frontier, double t) {
    if (!tty_ && shown_ && t < last_ + 10) return;
    std::fprintf(stderr, "%s  %s%zu regions, frontier %zu, %.0f regions/s, %.1f s%s", tty_ ? "\r" : "", label_.c_str(),
                 regions, frontier, t > 0 ? static_cast<double>(regions) / t : 0.0, t, tty_ ? "   " : "\n");
    shown_ = true;
    last_ = t;
}

void SolveProgressLine::end_line() {
    if (tty_ && shown_) std::fprintf(stderr, "\n");
    shown_ = false;
}

void SolveProgressLine::close(std::size_t regions, double seconds) {
    end_line();
    if (!tty_) std::fprintf(stderr, "  %s%zu regions, done in %.1f s\n", label_.c_str(), regions, seconds);
}

SolveProgress solve_progress(bool quiet, const std::shared_ptr<SolveProgressLine>& line) {
    if (quiet) return {};
    return [line](std::size_t regions, std::size_t frontier, double t) { line->report(regions, frontier, t); };
}

void require_threads(int threads) {
    if (threads < 1) throw OptionError("--threads = " + std::to_string(threads) + ": must be >= 1");
}

void require_samples(long long samples, long long at_least) {
    if (samples < at_least || samples > max_samples)
        throw OptionError("--samples = " + std::to_string(samples) + ": must satisfy " + std::to_string(at_least) +
                          " <= samples <= " + std::to_string(max_samples));
}

// It must be a directory (or a file, for want_dir false) that exists and is writable, or one
// whose nearest existing ancestor is a writable directory.
void require_writable(const std::string& option, const std::string& path, bool want_dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path p = fs::absolute(path, ec);
    if (fs::exists(p, ec)) {
        if (want_dir != fs::is_directory(p, ec))
            throw InputError(option + " " + path + ": exists and is " + (want_dir ? "not a directory" : "a directory"));
        if (::access(p.c_str(), W_OK) != 0) throw InputError(option + " " + path + ": not writable");
        return;
    }
    fs::path a = p.parent_path();
    while (!a.empty() && a != a.root_path() && !fs::exists(a, ec)) a = a.parent_path();
    if (!fs::is_directory(a, ec) || ::access(a.c_str(), W_OK | X_OK) != 0)
        throw InputError(option + " " + path + ": cannot be created (" + a.string() + " is not a writable directory)");
}

namespace {

double parse_number(const std::string& item) {
    size_t used = 0;
    double x = 0;
    try {
        x = std::stod(item, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(x))
        throw OptionError("--theta: '" + item + "' is not a finite number");
    return x;
}

}  // namespace

Eigen::VectorXd parse_theta(const std::string& text, const ParamBox& box) {
    std::vector<double> v;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) v.push_back(parse_number(item));
    if (v.size() != static_cast<size_t>(box.lo.size())) {
        std::string names;
        for (const auto& n : box.names) names += (names.empty() ? "" : ", ") + n;
        throw OptionError("--theta = " + text + ": expected " + std::to_string(box.lo.size()) +
                          " comma-separated values (" + names + ")");
    }
    return Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

PartitionOptions partition_options(const std::string& file, int threads, bool quiet,
                                   const std::shared_ptr<SolveProgressLine>& line) {
    PartitionOptions po;
    po.file = file;
    po.threads = threads;
    if (file.empty()) po.progress = solve_progress(quiet, line);
    return po;
}

Partition cli_partition(const LoadedProblem& lp, const std::string& file, int threads, bool quiet) {
    const auto line = std::make_shared<SolveProgressLine>("solve: ");
    const PartitionOptions po = partition_options(file, threads, quiet, line);
    Partition part = partition_of(lp, po);
    if (po.progress) line->close(part.regions.size(), part.seconds);
    return part;
}

void add_search_options(CLI::App* sub, SearchCliOptions& o, const std::string& when) {
    sub->add_option("--time-limit", o.time_limit,
                    "seconds of solving a formulation before it counts as too large (default 60)" + when);
    sub->add_option("--max-candidates", o.max_candidates, "try only the N cheapest candidates (default 0: all)");
    sub->add_option("--scripts", o.scripts, "operator scripts to measure fidelity on (JSON; default built-in)");
    sub->add_option(
        "--target", o.target,
        "cortex-m4f (default), cortex-m0plus or other: whose code the flash budget counts besides the tables");
    sub->add_option("--tables", o.tables,
                    "tree, lattice or auto (default): the first-move law as a point-location tree or a lattice "
                    "(max-min of its laws, no tree); auto takes the smaller flash within --max-operations");
    sub->add_option("--max-operations", o.max_operations,
                    "most multiply-adds and comparisons per call the tables may take in the worst case (default 0: "
                    "no limit); auto chooses within it, and fails when neither representation is");
}

ExploreOptions explore_options(const SearchCliOptions& o, int threads, bool quiet) {
    if (!(o.time_limit > 0) || !std::isfinite(o.time_limit))
        throw OptionError("--time-limit = " + std::to_string(o.time_limit) + ": must be a finite number > 0");
    if (o.max_candidates < 0)
        throw OptionError("--max-candidates = " + std::to_string(o.max_candidates) + ": must be >= 0");
    if (o.max_operations < 0)
        throw OptionError("--max-operations = " + std::to_string(o.max_operations) + ": must be >= 0");
    ExploreOptions eo;
    eo.tables = parse_tables(o.tables);
    eo.max_operations = static_cast<std::size_t>(o.max_operations);
    eo.threads = threads;
    eo.solve_time_limit = o.time_limit;
    eo.max_candidates = static_cast<std::size_t>(o.max_candidates);
    eo.target = parse_target(o.target);
    if (!o.scripts.empty()) eo.scripts = read_operator_scripts(o.scripts);
    if (!quiet) eo.progress = [](const std::string& l) { std::fprintf(stderr, "  explore: %s\n", l.c_str()); };
    return eo;
}

std::vector<std::string> write_exploration(const LoadedProblem& lp, const ExploreResult& res,
                                           const std::string& output) {
    std::vector<GeneratedFile> files = {
        {"explore.md", explore_markdown(res)}, {"explore.csv", explore_csv(res)}, {"explore.json", explore_json(res)}};
    if (res.chosen >= 0) {
        std::string description;
        const CraneProblem chosen = chosen_problem(lp, res, description);
        files.push_back({"chosen.json", crane_file_text(chosen, description)});
    }
    write_files(output, files);
    std::vector<std::string> names;
    for (const GeneratedFile& f : files) names.push_back(f.name);
    if (explore_plot(res, (std::filesystem::path(output) / "explore.png").string())) names.push_back("explore.png");
    return names;
}

void add_problem_file(CLI::App* sub, std::string& file) {
    sub->add_option("FILE", file, "crane parameter file or generic mpQP file (JSON)")->required();
}

void add_threads_quiet(CLI::App* sub, int& threads, bool& quiet) {
    sub->add_option("--threads", threads, "worker threads (default 2)");
    sub->add_flag("-q,--quiet", quiet, "no progress on stderr");
}

}  // namespace empcc::cli
