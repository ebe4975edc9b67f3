// libFuzzer target: what a controller directory is checked for before its code runs
// (tools/controller_dir.hpp). The first byte picks the check: 0, the manifest parser and the
// #define reader on the rest; 2, a family's config header (parse_family_config); 3, the console's
// WebAssembly module checker (wasm_problem); any other, the compiled object's checker (ELF parsing
// of hostile bytes).
// A result or an InputError; anything else is a finding.
#include "core/error.hpp"
#include "tools/controller_dir.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
    if (data[0] == 0) {
        try {
            (void)empcc::parse_manifest(rest, "fuzz");
        } catch (const empcc::InputError&) {
        }
        (void)empcc::define_string(rest, "TF_MPC_INPUT_HASH");
    } else if (data[0] == 2) {
        try {  // a family's config header, the loader's first read of a family directory
            (void)empcc::parse_family_config(rest, "tf", 64, "fuzz");
        } catch (const empcc::InputError&) {
        }
    } else if (data[0] == 3) {
        (void)empcc::wasm_problem(rest, {"memory", "console_io", "console_eval", "console_alpha"});
    } else {
        (void)empcc::object_problem(rest, "tf");
    }
    return 0;
}
