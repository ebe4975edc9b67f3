// Internal: PNG figures through gnuplot (Debian gnuplot-nox), shared by the partition slices
// and the simulation figures.
#pragma once
#include <string>
#include <vector>

namespace empcc {

// Runs `commands` (gnuplot statements, without terminal and output) into png at width x
// height pixels: the PNG and the script are temporaries (AtomicFile, core/files.hpp), the PNG
// renamed into place when gnuplot succeeds. InputError if gnuplot is missing or fails, naming
// png. The caller's data files are its own AtomicFile temporaries, never committed.
void run_gnuplot(const std::string& commands, const std::string& png, int width, int height);

// A string as a gnuplot single-quoted literal (quotes doubled).
std::string gnuplot_quote(const std::string& s);

}  // namespace empcc
