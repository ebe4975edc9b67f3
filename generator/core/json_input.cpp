#include "core/json_input.hpp"

#include "core/error.hpp"

#include <fstream>
#include <set>
#include <sstream>
#include <vector>

namespace empcc {

namespace {

using nlohmann::json;

// What the readers accept before looking at any field. The largest real input, an mpQP file of
// a long horizon, is a few MB and nests three levels; the limits leave room for any such file
// and keep a hostile one from exhausting the stack (nlohmann's values nest recursively) or
// the memory.
constexpr std::size_t max_file_bytes = std::size_t{256} << 20;
constexpr int max_nesting = 64;

// Nesting depth and NUL bytes, outside and inside strings, before nlohmann sees the text: its
// lexer takes a NUL for the end of the input, so whatever follows one would be ignored.
void check_json_shape(const std::string& text, const std::string& source) {
    if (text.size() > max_file_bytes)
        throw InputError(source + ": " + std::to_string(text.size()) + " bytes: larger than the limit of " +
                         std::to_string(max_file_bytes) + " bytes");
    int depth = 0;
    bool in_string = false, escaped = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (c == '\0') throw InputError(source + ": invalid JSON: NUL byte at offset " + std::to_string(i));
        if (in_string) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > max_nesting)
                throw InputError(source + ": invalid JSON: nested deeper than " + std::to_string(max_nesting) +
                                 " levels at offset " + std::to_string(i));
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
}

}  // namespace

json parse_json(const std::string& json_text, const std::string& source) {
    check_json_shape(json_text, source);
    // A key twice in one object: nlohmann keeps the last, which hides a typo'd override.
    std::vector<std::set<std::string>> keys;
    const json::parser_callback_t unique_keys = [&](int, json::parse_event_t event, json& parsed) {
        if (event == json::parse_event_t::object_start) keys.emplace_back();
        else if (event == json::parse_event_t::object_end) keys.pop_back();
        else if (event == json::parse_event_t::key && !keys.back().insert(parsed.get<std::string>()).second)
            throw InputError(source + ": invalid JSON: key \"" + parsed.get<std::string>() + "\" appears twice in one object");
        return true;
    };
    try {
        return json::parse(json_text, unique_keys);
    } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
        throw InputError(source + ": invalid JSON: " + e.what());
    }
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open file");
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (size > static_cast<std::streamoff>(max_file_bytes))
        throw InputError(path + ": " + std::to_string(size) + " bytes: larger than the limit of " +
                         std::to_string(max_file_bytes) + " bytes");
    in.seekg(0);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string dump_json(const nlohmann::json& j, int indent) {
    return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace empcc
