// Internal: PNG figures through gnuplot (Debian gnuplot-nox), shared by the partition slices
// and the simulation figures.
#pragma once
#include <string>
#include <vector>

namespace empcc {

// Runs `commands` (gnuplot statements, without terminal and output) into png at width x
// height pixels: the PNG and the script are temporaries (AtomicFile, core/files.hpp), the PNG
// renamed into place when gnuplot succeeds. gnuplot is run without a shell. InputError if gnuplot is missing or
// fails, naming png. The caller's data files are its own AtomicFile temporaries, never committed.
void run_gnuplot(const std::string& commands, const std::string& png, int width, int height);

// Text as a gnuplot single-quoted string, the one way text reaches a gnuplot script: quotes
// doubled, control bytes as \xHH. gnuplot substitutes neither `commands` nor @macros in such
// a string and reads no escape in it, so with no line break it is text, whatever it holds.
std::string gnuplot_quote(const std::string& s);

// A file gnuplot reads or writes, quoted: relative ones as ./path, so that gnuplot's special
// names ('<command', '|command', '-', '+', '$block', '') never apply. InputError naming the
// path if it holds a control byte (which gnuplot_quote would change).
std::string gnuplot_file(const std::string& path);

}  // namespace empcc
