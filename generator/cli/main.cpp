// empcc command-line tool: parses, calls the library (pipeline/, tools/, explore/), prints;
// one cmd_<name>.cpp per subcommand. Exit codes: 0 success, 1 usage error, 2 bad input file
// or value, 3 numerical failure.
#include "cli/commands.hpp"
#include "core/error.hpp"

#include <cstdio>
#include <new>

using namespace empcc;
using namespace empcc::cli;

namespace {

// The parsed subcommand, run; its exit status, or the exception's class as one.
int run(const std::vector<Command>& commands) {
    try {
        for (const auto& [sub, command] : commands)
            if (*sub) return command();
        return 1;
    } catch (const OptionError& e) {
        std::fprintf(stderr, "empcc: error: %s\nRun with --help for more information.\n", e.what());
        return exit_usage;
    } catch (const InputError& e) {
        std::fprintf(stderr, "empcc: error: %s\n", e.what());
        return exit_input;
    } catch (const Infeasible& e) {
        std::fprintf(stderr, "empcc: infeasible: %s\n", e.what());
        return exit_numerical;
    } catch (const NumericalError& e) {
        std::fprintf(stderr, "empcc: numerical failure: %s\n", e.what());
        return exit_numerical;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "empcc: out of memory (the problem or an option asks for more than this machine has)\n");
        return exit_numerical;
    } catch (const std::exception& e) {  // a library's own exception: still a clear line and a failure code
        std::fprintf(stderr, "empcc: internal error: %s\n", e.what());
        return exit_numerical;
    }
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"empcc: explicit-MPC compiler for overhead cranes (parametric QP -> C99 controller)"};
    app.require_subcommand(1);
    app.footer(
        "Exit codes: 0 ok, 1 usage error (a bad command line or option value), 2 bad input file, 3 numerical failure.");
    const std::vector<Command> commands = {add_check(app),    add_qp(app),       add_alpha(app),
                                           add_solve(app),    add_generate(app), add_plot(app),
                                           add_simulate(app), add_verify(app),   add_explore(app),
                                           add_console(app)};
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : exit_usage;
    }
    return run(commands);
}
