// Shared test fixtures: the controllers tests/CMakeLists.txt generates, and copies of them
// tampered with as an attacker would (the manifest rewritten to match).
#pragma once
#include "scratch.hpp"
#include "emit/emit.hpp"

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace empcc::test {

inline std::string generated(const std::string& prefix) {
    return std::string(EMPCC_GENERATED_DIR) + "/generated_" + prefix;
}

inline std::string read_text(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

// The manifest of dir rewritten for the files it lists as they now are: a consistent
// controller directory, which whatever loads it has to judge by its content.
inline void rewrite_manifest(const std::filesystem::path& dir) {
    std::ostringstream manifest;
    std::istringstream lines(read_text(dir / controller_manifest));
    for (std::string hash, file; lines >> hash >> file;)
        manifest << file_hash((dir / file).string()) << "  " << file << "\n";
    std::ofstream(dir / controller_manifest) << manifest.str();
}

// A copy of the controller in `source` in a fresh temporary directory `name`, with the text of
// one of its files passed through edit, and the manifest rewritten.
inline std::filesystem::path tampered_copy_of(const std::filesystem::path& source, const std::string& name,
                                              const std::string& file,
                                              const std::function<std::string(const std::string&)>& edit) {
    namespace fs = std::filesystem;
    const fs::path dir = empcc_test::scratch_dir() / ("empcc_test_" + name);
    fs::remove_all(dir);
    fs::copy(source, dir);
    const std::string text = edit(read_text(dir / file));
    std::ofstream(dir / file, std::ios::binary) << text;
    rewrite_manifest(dir);
    return dir;
}

// The same for generated controller `prefix`.
inline std::filesystem::path tampered_copy(const std::string& prefix, const std::string& name, const std::string& file,
                                           const std::function<std::string(const std::string&)>& edit) {
    return tampered_copy_of(generated(prefix), name, file, edit);
}

// Controller files (GenerateResult::files) written into a fresh temporary directory `name`, as
// generate writes them.
inline std::filesystem::path written(const std::vector<GeneratedFile>& files, const std::string& name) {
    const std::filesystem::path dir = empcc_test::scratch_dir() / ("empcc_test_" + name);
    std::filesystem::remove_all(dir);
    write_controller(dir.string(), files);
    return dir;
}

}  // namespace empcc::test
