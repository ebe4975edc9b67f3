// The subcommands: each cmd_<name>.cpp registers its options (add_<name>) and runs it.
#pragma once
#include "cli/common.hpp"
#include "explore/auto.hpp"
#include "family/family.hpp"

#include <optional>
#include <string>

namespace empcc::cli {

Command add_check(CLI::App& app);
Command add_qp(CLI::App& app);
Command add_alpha(CLI::App& app);
Command add_solve(CLI::App& app);
Command add_generate(CLI::App& app);
Command add_plot(CLI::App& app);
Command add_simulate(CLI::App& app);
Command add_verify(CLI::App& app);
Command add_explore(CLI::App& app);
Command add_console(CLI::App& app);

struct GenerateCliOptions {
    std::string output, prefix = "crane", real = "float", partition;
    std::optional<long long> flash_budget;  // explore within it (crane files)
    bool exact = false;  // the file's formulation whatever its size
    bool no_symmetry = false;  // full tables even when the problem is odd
    bool strict = false;  // with a budget: nothing unless a candidate keeps the fit
    long long max_members = static_cast<long long>(default_max_members);  // a crane with a hoist: most rope lengths of its family
    SearchCliOptions search;  // when exploring; its time limit also caps the file's own solve
    int threads = 2;
    bool quiet = false;
};

// The library's options of generate from the command line (OptionError for a bad value or a
// bad combination, before any work); progress drawn on line unless opt.quiet.
AutoOptions generate_auto_options(const LoadedProblem& lp, const GenerateCliOptions& opt,
                                  const std::shared_ptr<SolveProgressLine>& line);

// generate_auto's result written into opt.output and reported; the exit status (verify's
// after a fallback outside the fit). NumericalError when nothing fits.
int write_generated(const LoadedProblem& lp, const AutoController& r, const GenerateCliOptions& opt);

// generate on a crane file with a hoist section: its family, written and reported.
int generate_family_command(const LoadedProblem& lp, const GenerateCliOptions& opt);

// The check of a controller written as the closest candidate outside the fit: verify with
// 20000 samples; its exit status.
int verify_fallback(const std::string& file, const std::string& dir, int threads, bool quiet,
                    const std::string& scripts);

}  // namespace empcc::cli
