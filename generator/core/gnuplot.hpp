// Internal: PNG figures through gnuplot (Debian gnuplot-nox), shared by the partition slices
// and the simulation figures.
#pragma once
#include <string>
#include <vector>

namespace empcc {

// Runs `commands` (gnuplot statements, without terminal and output) into png at width x
// height pixels: the PNG is written to a temporary name and renamed, the script and the
// `scratch` files (the caller's data) are removed either way. InputError if gnuplot is
// missing or fails, naming png.
void run_gnuplot(const std::string& commands, const std::string& png, int width, int height,
                 const std::vector<std::string>& scratch = {});

// A string as a gnuplot single-quoted literal (quotes doubled).
std::string gnuplot_quote(const std::string& s);

}  // namespace empcc
