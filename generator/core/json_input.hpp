// The one way a file of the tool is read as JSON: size and nesting limits, no NUL byte, no key
// twice in one object, then nlohmann; every failure an InputError naming the file.
#pragma once
#include <nlohmann/json.hpp>

#include <string>

namespace empcc {

nlohmann::json parse_json(const std::string& text, const std::string& source);

// j as JSON text (indent as nlohmann's dump) for a file the tool writes: bytes that are not
// UTF-8 (a file name may hold any) become U+FFFD instead of an exception.
std::string dump_json(const nlohmann::json& j, int indent);

// The whole file as bytes (InputError "cannot open file", or over the size limit).
std::string read_file(const std::string& path);

}  // namespace empcc
