#include "core/json_input.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cstdint>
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
            if (escaped)
                escaped = false;
            else if (c == '\\')
                escaped = true;
            else if (c == '"')
                in_string = false;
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
        if (event == json::parse_event_t::object_start)
            keys.emplace_back();
        else if (event == json::parse_event_t::object_end)
            keys.pop_back();
        else if (event == json::parse_event_t::key && !keys.back().insert(parsed.get<std::string>()).second)
            throw InputError(source + ": invalid JSON: key \"" + parsed.get<std::string>() +
                             "\" appears twice in one object");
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

// Names label C comments, plots and tables: ASCII letters, digits and these, which none of
// them treats specially.
constexpr const char* name_punctuation = " _-+.,;=<>()[]/^@";

std::string name_error(const std::string& name) {
    if (name.empty()) return "must not be empty";
    for (const char c : name)
        if (!(static_cast<unsigned char>(c) < 0x80 && std::isalnum(static_cast<unsigned char>(c))) &&
            std::string(name_punctuation).find(c) == std::string::npos)
            return std::string("a name may hold only ASCII letters, digits and \"") + name_punctuation +
                   "\" (it labels C comments, plots and tables)";
    return "";
}

namespace field {

std::string show(const json& v) {
    constexpr std::size_t max_len = 80;  // a message stays one readable line
    const std::string s = v.dump();
    return s.size() <= max_len ? s : s.substr(0, max_len - 3) + "...";
}

std::string show(double v) { return show(json(v)); }

std::string Node::where() const { return source + ": " + (path.empty() ? "(top level)" : path); }

void Node::fail(const std::string& what) const { throw InputError(where() + " = " + show(value) + ": " + what); }

std::string Node::child_path(const std::string& key) const { return path.empty() ? key : path + "." + key; }

void check_object(const Node& n, const std::vector<std::string>& known) {
    if (!n.value.is_object()) n.fail("object expected");
    for (const auto& item : n.value.items())
        if (std::find(known.begin(), known.end(), item.key()) == known.end())
            throw InputError(n.source + ": " + n.child_path(item.key()) + ": unknown field");
}

std::optional<Node> find(const Node& obj, const std::string& key) {
    const auto it = obj.value.find(key);
    if (it == obj.value.end()) return std::nullopt;
    return Node{*it, obj.child_path(key), obj.source};
}

Node required(const Node& obj, const std::string& key) {
    if (auto n = find(obj, key)) return *n;
    throw InputError(obj.source + ": " + obj.child_path(key) + ": missing required field");
}

std::size_t array_size(const Node& n) {
    if (!n.value.is_array()) n.fail("array expected");
    return n.value.size();
}

Node element(const Node& arr, std::size_t i) {
    return Node{arr.value[i], arr.path + "[" + std::to_string(i) + "]", arr.source};
}

// Non-finite values never get here: nlohmann refuses to parse 1e999 (out_of_range.406).
double number(const Node& n) {
    if (!n.value.is_number()) n.fail("number expected");
    return n.value.get<double>();
}

int integer(const Node& n) {
    if (!n.value.is_number_integer()) n.fail("integer expected");
    // nlohmann stores non-negative integers as uint64 and negative ones as int64.
    const bool fits = n.value.is_number_unsigned()
                          ? n.value.get<std::uint64_t>() <= static_cast<std::uint64_t>(INT_MAX)
                          : n.value.get<std::int64_t>() >= INT_MIN && n.value.get<std::int64_t>() <= INT_MAX;
    if (!fits) n.fail("integer out of range");
    return n.value.get<int>();
}

std::string text(const Node& n) {
    if (!n.value.is_string()) n.fail("string expected");
    return n.value.get<std::string>();
}

std::string name(const Node& n) {
    const std::string s = text(n);
    if (const std::string why = name_error(s); !why.empty()) n.fail(why);
    return s;
}

std::vector<int> nonempty_int_array(const Node& n) {
    const std::size_t size = array_size(n);
    if (size == 0) n.fail("must not be empty");
    std::vector<int> v;
    for (std::size_t i = 0; i < size; ++i) v.push_back(integer(element(n, i)));
    return v;
}

void check_less(const Node& obj, const std::string& lo_key, double lo, const std::string& hi_key, double hi) {
    if (lo < hi) return;
    const Node hi_node = required(obj, hi_key);
    required(obj, lo_key).fail("must be < " + hi_node.path + " (= " + show(hi_node.value) + ")");
}

}  // namespace field

}  // namespace empcc
