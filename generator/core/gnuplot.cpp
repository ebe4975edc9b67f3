#include "core/gnuplot.hpp"

#include "core/error.hpp"
#include "core/files.hpp"

#include <cstdlib>

namespace empcc {

std::string gnuplot_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
    return q + "'";
}

void run_gnuplot(const std::string& commands, const std::string& png, int width, int height) {
    // The PNG is gnuplot's output into a temporary created here (so gnuplot opens no name anyone
    // could have planted), the script a temporary that goes with this call.
    AtomicFile out(png), script(png + ".gp");
    script.out() << "set terminal pngcairo size " << width << "," << height << "\nset output "
                 << gnuplot_quote(out.temp_path()) << "\n" << commands;
    script.out().flush();
    if (!script.out()) throw InputError(png + ": cannot write the plot script next to it");
    const int rc = std::system(("gnuplot " + gnuplot_quote(script.temp_path()) + " 2>&1").c_str());
    if (rc != 0)
        throw InputError(png + ": gnuplot failed or is missing (Debian: gnuplot-nox), exit status " + std::to_string(rc));
    out.commit();
}

}  // namespace empcc
