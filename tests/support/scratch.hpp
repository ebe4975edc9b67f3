// Where the tests write: a scratch folder in their build directory (EMPCC_TEST_SCRATCH, set by
// tests/CMakeLists.txt), never the working directory or the system's temporary folder.
#pragma once
#include <filesystem>

namespace empcc_test {

inline std::filesystem::path scratch_dir() {
    static const std::filesystem::path dir = [] {
        const std::filesystem::path d(EMPCC_TEST_SCRATCH);
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

}  // namespace empcc_test
