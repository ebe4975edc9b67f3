#include "core/gnuplot.hpp"

#include "core/error.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace empcc {

std::string gnuplot_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
    return q + "'";
}

void run_gnuplot(const std::string& commands, const std::string& png, int width, int height,
                 const std::vector<std::string>& scratch) {
    const std::filesystem::path out(png);
    const std::string script = png + ".gp.tmp", tmp_png = png + ".tmp";
    std::error_code ec;
    const auto cleanup = [&] {
        std::filesystem::remove(script, ec);
        for (const std::string& f : scratch) std::filesystem::remove(f, ec);
    };
    {
        std::ofstream f(script);
        f << "set terminal pngcairo size " << width << "," << height << "\nset output " << gnuplot_quote(tmp_png)
          << "\n" << commands;
        if (!f) {
            cleanup();
            throw InputError(png + ": cannot write the plot script next to it");
        }
    }
    const int rc = std::system(("gnuplot " + gnuplot_quote(script) + " 2>&1").c_str());
    cleanup();
    if (rc != 0) {
        std::filesystem::remove(tmp_png, ec);
        throw InputError(png + ": gnuplot failed or is missing (Debian: gnuplot-nox), exit status " + std::to_string(rc));
    }
    std::filesystem::rename(tmp_png, out, ec);
    if (ec) throw InputError(png + ": cannot write (" + ec.message() + ")");
}

}  // namespace empcc
