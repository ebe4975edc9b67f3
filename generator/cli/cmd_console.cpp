// empcc console CTRL_DIR -o SITE: the operator's seat in a browser (tools/console.hpp), written
// as a static page that opens from the file system.
#include "cli/commands.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "tools/console.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>

namespace empcc::cli {

namespace {

struct ConsoleArgs {
    std::string dir, output, crane;
    bool quiet = false;
};

int cmd_console(const ConsoleArgs& opt) {
    require_writable("-o", opt.output, true);
    const OutputClaim claim("-o", opt.output, true, {opt.crane, opt.dir, ""});
    if (!opt.quiet)
        std::fprintf(stderr, "  console: checking and compiling the controller in %s (host, then WebAssembly)\n",
                     opt.dir.c_str());
    const ConsoleSite site = build_console({opt.dir, opt.crane});
    write_files(opt.output, site.files);
    std::printf("controller      %s_mpc from %s (%s, %s), alpha = %.9g m/s; WebAssembly %zu bytes\n",
                site.prefix.c_str(), opt.dir.c_str(), site.real.c_str(), site.representation.c_str(), site.alpha,
                site.controller_wasm_bytes);
    std::printf("plant           nonlinear eq. (1) of %s, RK4 at 1 ms (simulate's code); WebAssembly %zu bytes\n",
                site.crane_source.c_str(), site.plant_wasm_bytes);
    if (site.hoist)
        std::printf("hoist           the family on the crane's hoist: ArrowDown lowers, ArrowUp raises; w1 = alpha(l)\n");
    std::printf("ghost           ZV shaping%s, alpha = %.9g m/s%s\n", site.hoist ? " scheduled on the rope length" : "",
                site.zv_alpha, site.hoist ? " at the file's rope length" : "");
    std::printf("written         %s/index.html (open it in a browser: arrow keys jog)\n", opt.output.c_str());
    return 0;
}

}  // namespace

Command add_console(CLI::App& app) {
    auto o = std::make_shared<ConsoleArgs>();
    auto* c = app.add_subcommand("console", "the operator's seat: a page that runs the controller on the crane, live");
    c->add_option("DIR", o->dir, "generated controller directory")->required();
    c->add_option("-o,--output", o->output, "output directory of the page (index.html and its files)")->required();
    c->add_option("--crane", o->crane,
                  "the crane file DIR was generated from (checked as simulate checks it; default: the reduced "
                  "formulation DIR holds)");
    c->add_flag("-q,--quiet", o->quiet, "no progress on stderr");
    return {c, [o] { return cmd_console(*o); }};
}

}  // namespace empcc::cli
