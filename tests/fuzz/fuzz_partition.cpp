// libFuzzer target: the partition file reader (binary and JSON), which takes a path: each
// input is written to a file of this process and read back. A partition or an InputError;
// anything else is a finding.
#include "core/error.hpp"
#include "engine/partition_io.hpp"

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

void read_as(const std::uint8_t* data, std::size_t size, const std::string& path) {
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    try {
        (void)empcc::read_partition(path);
    } catch (const empcc::InputError&) {
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::string base = "/tmp/empcc_fuzz_partition_" + std::to_string(::getpid());
    read_as(data, size, base + ".bin");
    read_as(data, size, base + ".json");
    return 0;
}
