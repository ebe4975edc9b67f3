// What the commands share: exit codes, the solve's progress line, option checks, the
// partition and exploration options, and the table of a registered subcommand.
#pragma once
#include "explore/explore.hpp"
#include "pipeline/pipeline.hpp"

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace empcc::cli {

constexpr int exit_usage = 1, exit_input = 2, exit_numerical = 3;

// A registered subcommand and what runs it once parsed.
using Command = std::pair<CLI::App*, std::function<int()>>;

// The solve's progress on stderr (unless --quiet): rewritten in place on a terminal; in a log
// (stderr not a terminal) one line at the first report, then every 10 s, and one at the end.
class SolveProgressLine {
  public:
    explicit SolveProgressLine(std::string label);
    void report(std::size_t regions, std::size_t frontier, double t);
    // Ends the line drawn in place, before other progress lines follow.
    void end_line();
    void close(std::size_t regions, double seconds);

  private:
    std::string label_;
    bool tty_, shown_ = false;
    double last_ = 0;
};

// A progress callback of the engine drawing on line (empty when quiet).
SolveProgress solve_progress(bool quiet, const std::shared_ptr<SolveProgressLine>& line);

void require_threads(int threads);
// Random samples are drawn all at once: at most max_samples.
constexpr long long max_samples = 10'000'000;
void require_samples(long long samples, long long at_least);
// An output path is checked before minutes of work (nothing is created here).
void require_writable(const std::string& option, const std::string& path, bool want_dir);
Eigen::VectorXd parse_theta(const std::string& text, const ParamBox& box);

// The partition options of generate, verify and plot: --partition, --threads, progress on line.
PartitionOptions partition_options(const std::string& file, int threads, bool quiet,
                                   const std::shared_ptr<SolveProgressLine>& line);
// partition_of with its progress line (closed when it was drawn).
Partition cli_partition(const LoadedProblem& lp, const std::string& file, int threads, bool quiet);

// The options of the search for a formulation, as explore and generate take them.
struct SearchCliOptions {
    double time_limit = ExploreOptions{}.solve_time_limit;  // a formulation's solve [s]
    long long max_candidates = 0;  // the cheapest ones only; 0: all
    std::string scripts;  // operator scripts file ("": built-in)
    std::string target = target_name(CodeTarget::CortexM4F);  // whose code the flash counts
    std::string tables = tables_name(Tables::Auto);  // tree, lattice or auto
    long long max_operations = 0;  // per call; 0: no limit
};
void add_search_options(CLI::App* sub, SearchCliOptions& o, const std::string& when);
// The explorer's options from the command line; the budget, cache and the file's own status
// are the caller's.
ExploreOptions explore_options(const SearchCliOptions& o, int threads, bool quiet);
// The table, the plot and the chosen crane file into output; their names.
std::vector<std::string> write_exploration(const LoadedProblem& lp, const ExploreResult& res,
                                           const std::string& output);

void add_problem_file(CLI::App* sub, std::string& file);
// --threads and -q, as solve, generate and verify take them.
void add_threads_quiet(CLI::App* sub, int& threads, bool& quiet);

}  // namespace empcc::cli
