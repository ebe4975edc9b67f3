// empcc generate FILE -o DIR: the whole pipeline, the C controller written into DIR; the
// budget decision is the library's (explore/auto.hpp).
#include "cli/commands.hpp"
#include "cli/report.hpp"
#include "core/error.hpp"
#include "core/files.hpp"

#include <cstdio>
#include <filesystem>

namespace empcc::cli {

namespace {

void check_budget_options(const LoadedProblem& lp, const GenerateCliOptions& opt) {
    if (!opt.flash_budget) return;
    if (*opt.flash_budget < 1)
        throw OptionError("--flash-budget = " + std::to_string(*opt.flash_budget) + ": must be >= 1");
    if (opt.exact) throw OptionError("--flash-budget and --exact exclude each other");
    if (opt.no_symmetry)
        throw OptionError(
            "--flash-budget and --no-symmetry exclude each other (the candidates are sized with symmetry)");
    if (!opt.partition.empty())
        throw OptionError(
            "--flash-budget and --partition exclude each other (a partition file is of the file's own formulation)");
    if (!lp.is_crane()) throw OptionError("--flash-budget: " + lp.path + " is not a crane file");
}

GenerateOptions generate_options(const GenerateCliOptions& opt, const std::shared_ptr<SolveProgressLine>& line) {
    GenerateOptions go;
    go.partition = partition_options(opt.partition, opt.threads, opt.quiet, line);
    go.prefix = opt.prefix;
    go.real = parse_real(opt.real);
    go.target = parse_target(opt.search.target);
    go.symmetry = !opt.no_symmetry;
    go.tables = parse_tables(opt.search.tables);
    if (opt.search.max_operations < 0)
        throw OptionError("--max-operations = " + std::to_string(opt.search.max_operations) + ": must be >= 0");
    go.max_operations = static_cast<std::size_t>(opt.search.max_operations);
    if (!opt.quiet)
        go.stage = [line](const std::string& what) {
            line->end_line();
            std::fprintf(stderr, "  generate: %s\n", what.c_str());
        };
    return go;
}

std::string explore_dir_of(const GenerateCliOptions& opt) {
    return (std::filesystem::path(opt.output) / "explore").string();
}

GenerateReport report_of(const GenerateCliOptions& opt) {
    return {opt.output, opt.real, opt.search.target, opt.partition};
}

// The exploration's files and, when it generated one, the controller; verify's status when
// the controller is the closest candidate outside the fit.
int write_budgeted(const LoadedProblem& lp, const BudgetedController& b, const GenerateCliOptions& opt) {
    const std::string explore_dir = explore_dir_of(opt);
    for (const std::string& w : b.exploration.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    write_exploration(lp, b.exploration, explore_dir);
    if (!b.fits() || (opt.strict && !b.within_fit()))
        throw NumericalError("generate: " + no_fit_message(lp, b.exploration) +
                             "; the table of every candidate is in " + explore_dir + "/explore.md" +
                             (b.fits() ? " (--strict: nothing written)" : ""));
    write_controller(opt.output, b.generated.files);
    print_budget_choice(b, explore_dir);
    print_generate_result(lp.path, b.generated, report_of(opt));
    if (b.within_fit()) return 0;
    std::fprintf(stderr,
                 "warning: ==========================================================================\n"
                 "warning: %s\n"
                 "warning: the controller in %s is that closest candidate (its header says so); it is\n"
                 "warning: verified now, and generate exits 0 only if verify passes (--strict: no controller)\n"
                 "warning: ==========================================================================\n",
                 no_fit_message(lp, b.exploration).c_str(), opt.output.c_str());
    std::printf("\n");
    return verify_fallback(lp.path, opt.output, opt.threads, opt.quiet, opt.search.scripts);
}

int cmd_generate(const std::string& file, const GenerateCliOptions& opt) {
    check_prefix(opt.prefix);
    parse_real(opt.real);  // OptionError before any work
    if (opt.output.empty()) throw OptionError("-o: an output directory is required");
    require_writable("-o", opt.output, true);
    require_threads(opt.threads);
    const OutputClaim claim("-o", opt.output, true, {file, opt.partition, opt.search.scripts});
    const LoadedProblem lp = load_problem(file);
    if (lp.is_crane() && lp.crane.hoist) return generate_family_command(lp, opt);
    const auto line = std::make_shared<SolveProgressLine>("solve: ");
    const AutoOptions ao = generate_auto_options(lp, opt, line);
    const AutoController r = generate_auto(lp, ao);
    line->end_line();
    return write_generated(lp, r, opt);
}

}  // namespace

AutoOptions generate_auto_options(const LoadedProblem& lp, const GenerateCliOptions& opt,
                                  const std::shared_ptr<SolveProgressLine>& line) {
    AutoOptions ao;
    ao.explore = explore_options(opt.search, opt.threads, opt.quiet);  // bad values fail before any work
    ao.explore.real = parse_real(opt.real);  // the budget is of the tables generate writes
    check_budget_options(lp, opt);
    if (opt.flash_budget) ao.flash_budget = static_cast<std::size_t>(*opt.flash_budget);
    ao.exact = opt.exact;
    ao.strict = opt.strict;
    ao.cache_dir = (std::filesystem::path(explore_dir_of(opt)) / "cache").string();
    ao.generate = generate_options(opt, line);
    ao.notice = [line](const std::string& what) {
        line->end_line();
        std::fprintf(stderr, "  generate: %s\n", what.c_str());
    };
    return ao;
}

int write_generated(const LoadedProblem& lp, const AutoController& r, const GenerateCliOptions& opt) {
    if (r.explored()) return write_budgeted(lp, *r.budgeted, opt);
    write_controller(opt.output, r.own.files);
    print_generate_result(lp.path, r.own, report_of(opt));
    return 0;
}

Command add_generate(CLI::App& app) {
    auto file = std::make_shared<std::string>();
    auto o = std::make_shared<GenerateCliOptions>();
    auto* generate =
        app.add_subcommand("generate", "the whole pipeline: alpha, solve, merge, tree, emit the C controller");
    add_problem_file(generate, *file);
    generate->add_option("-o,--output", o->output, "output directory for the C files")->required();
    generate->add_option("--prefix", o->prefix, "C prefix of every symbol and file (default crane)");
    generate->add_option("--real", o->real,
                         "float (default), double, or q31 (int32 fixed point, for cores without an FPU)");
    generate->add_option("--partition", o->partition, "use this partition file (empcc solve -o) instead of solving");
    generate->add_option(
        "--flash-budget", o->flash_budget,
        "bytes of flash, tables (of the --real type) and code (on --target): the file's own formulation if it "
        "fits, else the one closest to the full MPC within them (default 32768 when the file's own is "
        "estimated too large; a crane with a hoist: the whole family's, default 65536)");
    generate->add_flag(
        "--strict", o->strict,
        "with a budget: fail (exit 3) when no candidate keeps the fit to the full MPC, instead of writing the closest");
    generate->add_option("--max-members", o->max_members,
                         "a crane with a hoist: most rope lengths in its family (default 12)");
    generate->add_flag("--exact", o->exact, "the file's own formulation, however large");
    generate->add_flag("--no-symmetry", o->no_symmetry,
                       "full tables even when u0(-theta) = -u0(theta) holds (by default half, mirrored at run time)");
    add_search_options(generate, o->search, "; the file's own one included unless --exact");
    add_threads_quiet(generate, o->threads, o->quiet);
    return {generate, [file, o] { return cmd_generate(*file, *o); }};
}

}  // namespace empcc::cli
