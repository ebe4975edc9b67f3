// empcc check FILE: validate a crane or mpQP file and print a summary.
#include "cli/commands.hpp"
#include "cli/report.hpp"

#include <cstdio>
#include <memory>

namespace empcc::cli {

namespace {

int cmd_check(const std::string& file) {
    const LoadedProblem lp = load_problem(file);
    if (lp.is_crane())
        print_crane_summary(lp.crane);
    else
        std::printf("mpQP file       %s\n", file.c_str());
    print_dimensions(lp.mpqp);
    std::printf("ok\n");
    return 0;
}

}  // namespace

Command add_check(CLI::App& app) {
    auto file = std::make_shared<std::string>();
    auto* check = app.add_subcommand("check", "validate a crane or mpQP file and print a summary");
    add_problem_file(check, *file);
    return {check, [file] { return cmd_check(*file); }};
}

}  // namespace empcc::cli
