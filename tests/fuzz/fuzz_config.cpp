// libFuzzer target: the crane and mpQP file readers. Any input must end in a problem or an
// InputError; anything else (another exception, a crash, a sanitizer report) is a finding.
#include "core/error.hpp"
#include "crane/crane_file.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        (void)empcc::parse_crane_problem(text, "fuzz.json");
    } catch (const empcc::InputError&) {
    }
    try {
        (void)empcc::parse_mpqp(text, "fuzz.json");
    } catch (const empcc::InputError&) {
    }
    return 0;
}
