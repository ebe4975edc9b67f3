// empcc plot FILE -o PNG: a 2-D slice of the partition, coloured by u0 (gnuplot).
#include "cli/commands.hpp"
#include "core/error.hpp"
#include "core/files.hpp"
#include "tools/plot.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

namespace empcc::cli {

namespace {

struct PlotArgs {
    std::string file, output, partition, slice = "0,1", at;
    int pixels = 400, threads = 2;
};

std::string slice_title(const std::string& file, const ParamBox& box, const SliceOptions& so) {
    std::ostringstream title;
    title << std::filesystem::path(file).filename().string() << ": u0 on " << box.names[static_cast<std::size_t>(so.x)]
          << " x " << box.names[static_cast<std::size_t>(so.y)] << (box.lo.size() > 2 ? " at" : "");
    for (Eigen::Index i = 0; i < so.at.size(); ++i)
        if (i != so.x && i != so.y) title << " " << box.names[static_cast<std::size_t>(i)] << " = " << so.at(i);
    return title.str();
}

// The slice from the options: --pixels, --slice, --at over default_slice.
SliceOptions slice_options(const LoadedProblem& lp, const PlotArgs& opt) {
    const MpQP& qp = lp.mpqp;
    SliceOptions so = default_slice(lp);
    // A PNG of 4000 x 4000 is 16e6 point locations, minutes; beyond that the plot is not the tool.
    if (opt.pixels < 16 || opt.pixels > 4000)
        throw OptionError("--pixels = " + std::to_string(opt.pixels) + ": must satisfy 16 <= pixels <= 4000");
    so.pixels = opt.pixels;
    char rest = 0;
    if (std::sscanf(opt.slice.c_str(), "%d,%d%c", &so.x, &so.y, &rest) != 2)
        throw OptionError("--slice " + opt.slice + ": two comma-separated parameter indices expected, e.g. 0,1");
    if (!opt.at.empty()) so.at = parse_theta(opt.at, qp.theta_box);
    return so;
}

int cmd_plot(const PlotArgs& opt) {
    if (opt.output.empty()) throw OptionError("-o: an output PNG is required");
    require_writable("-o", opt.output, false);
    require_threads(opt.threads);
    const OutputClaim claim("-o", opt.output, false, {opt.file, opt.partition});
    const LoadedProblem lp = load_problem(opt.file);
    SliceOptions so = slice_options(lp, opt);
    const Partition part = cli_partition(lp, opt.partition, opt.threads, true);
    so.title = slice_title(opt.file, lp.mpqp.theta_box, so);
    const SliceStats st = plot_slice(part, lp.mpqp.theta_box, so, opt.output);
    std::printf("slice           %s\n", so.title.c_str());
    std::printf("regions         %zu of %zu cross the slice, %zu first-move laws; %zu of %d pixels in no region\n",
                st.regions, part.regions.size(), st.laws, st.infeasible, opt.pixels * opt.pixels);
    std::printf("written         %s\n", opt.output.c_str());
    return 0;
}

}  // namespace

Command add_plot(CLI::App& app) {
    auto a = std::make_shared<PlotArgs>();
    auto* plot = app.add_subcommand("plot", "draw a 2-D slice of the partition, coloured by u0, to a PNG (gnuplot)");
    add_problem_file(plot, a->file);
    plot->add_option("-o,--output", a->output, "PNG file")->required();
    plot->add_option("--partition", a->partition, "use this partition file instead of solving");
    plot->add_option("--slice", a->slice, "the two parameters on the axes, e.g. 0,1 (default)");
    plot->add_option("--at", a->at,
                     "all parameters, comma-separated; the axes' entries are ignored "
                     "(default: the box's centre, a crane's w1 at alpha)");
    plot->add_option("--pixels", a->pixels, "per axis (default 400)");
    plot->add_option("--threads", a->threads, "worker threads of the solve (default 2)");
    return {plot, [a] { return cmd_plot(*a); }};
}

}  // namespace empcc::cli
