// empcc console: the operator's seat in a browser. A static page (no server) that runs the
// generated controller, compiled to WebAssembly from the files its manifest check read, on the
// project's own nonlinear crane (targets/wasm/plant.cpp, the code simulate runs), with a ZV ghost
// crane on the same button presses. Nothing here writes files.
#pragma once
#include "core/files.hpp"

#include <string>
#include <vector>

namespace empcc {

struct ConsoleInputs {
    std::string dir;  // the controller directory
    // The crane file it was generated from (checked as simulate checks it: input hash, reduced
    // formulation); "": the reduced formulation the directory holds stands for it (the same crane,
    // limits and Ts; the ZV ghost then jogs at the controller's alpha).
    std::string crane_file;
};

struct ConsoleSite {
    std::vector<GeneratedFile> files;  // index.html, console.js, console.css, console_data.js
    std::string prefix, real, representation, crane_source;
    double alpha = 0, zv_alpha = 0;
    bool hoist = false;  // a family on its crane's hoist
    std::size_t controller_wasm_bytes = 0, plant_wasm_bytes = 0;
};

// The page for the controller in in.dir (a family of rope lengths with its crane file's hoist).
// InputError naming the directory or the file when the controller fails its checks (manifest,
// input hash, compiled objects, its WebAssembly module) or is not a crane's.
ConsoleSite build_console(const ConsoleInputs& in);

}  // namespace empcc
