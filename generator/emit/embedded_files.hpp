// Internal: templates/ and runtime_c/ compiled into the generator (embedded_files.cpp is
// written by CMake from them), so the empcc binary needs no data files at run time.
#pragma once
#include <string>

namespace empcc {

// The text of a file of the source tree, e.g. "templates/mpc.c.in"; throws if not embedded.
const std::string& embedded_file(const std::string& path);

}  // namespace empcc
