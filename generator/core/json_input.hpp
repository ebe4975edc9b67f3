// The one way a file of the tool is read as JSON: size and nesting limits, no NUL byte, no key
// twice in one object, then nlohmann; every failure an InputError naming the file.
#pragma once
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace empcc {

nlohmann::json parse_json(const std::string& text, const std::string& source);

// j as JSON text (indent as nlohmann's dump) for a file the tool writes: bytes that are not
// UTF-8 (a file name may hold any) become U+FFFD instead of an exception.
std::string dump_json(const nlohmann::json& j, int indent);

// The whole file as bytes (InputError "cannot open file", or over the size limit).
std::string read_file(const std::string& path);

// Why `name` cannot name a parameter, a constraint row or an operator script (theta_names,
// row_names, scripts[i].name): "" if it can. A name is not empty and holds only ASCII letters,
// digits and the few characters that no output treats specially (the message lists them).
std::string name_error(const std::string& name);

// Reading the fields of a parsed file: every refusal is an InputError
// "<source>: <field.path> = <value>: <what is wrong>", so a user can fix the file without reading
// the code. One set of readers for every file the tool takes (crane, mpQP, operator scripts).
namespace field {

// v as one readable line: nlohmann's shortest round-trip numbers, long arrays cut.
std::string show(const nlohmann::json& v);
std::string show(double v);

// A JSON value plus its position in the file.
struct Node {
    const nlohmann::json& value;
    std::string path;  // "" for the top level
    const std::string& source;

    std::string where() const;
    [[noreturn]] void fail(const std::string& what) const;
    std::string child_path(const std::string& key) const;
};

// Refuses anything that is not an object or has a key outside `known`.
void check_object(const Node& n, const std::vector<std::string>& known);
std::optional<Node> find(const Node& obj, const std::string& key);
Node required(const Node& obj, const std::string& key);
std::size_t array_size(const Node& n);
Node element(const Node& arr, std::size_t i);
double number(const Node& n);
int integer(const Node& n);
std::string text(const Node& n);
// A string that passes name_error.
std::string name(const Node& n);
std::vector<int> nonempty_int_array(const Node& n);
// obj.lo_key < obj.hi_key, both already read as lo and hi.
void check_less(const Node& obj, const std::string& lo_key, double lo, const std::string& hi_key, double hi);

}  // namespace field

}  // namespace empcc
