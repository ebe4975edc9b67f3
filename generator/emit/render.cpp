#include "emit/render.hpp"

#include "emit/embedded_files.hpp"
#include "core/error.hpp"

#include <regex>
#include <stdexcept>

namespace empcc {

std::string render_template(const std::string& name, const std::map<std::string, std::string>& values) {
    const std::string& text = embedded_file(name);
    std::string out;
    std::size_t pos = 0;
    static const std::regex placeholder("@([A-Z][A-Z0-9_]*)@");
    for (std::sregex_iterator it(text.begin(), text.end(), placeholder), end; it != end; ++it) {
        const auto& m = *it;
        const auto v = values.find(m[1].str());
        if (v == values.end()) throw NumericalError("generate: " + name + ": no value for @" + m[1].str() + "@");
        out.append(text, pos, static_cast<std::size_t>(m.position(0)) - pos);
        out += v->second;
        pos = static_cast<std::size_t>(m.position(0) + m.length(0));
    }
    out.append(text, pos, std::string::npos);
    return out;
}

std::string render_doc(const std::string& name, const std::map<std::string, std::string>& values) {
    std::string out = render_template("templates/doc/" + name + ".in", values);
    if (!out.empty() && out.back() == '\n') out.pop_back();
    return out;
}

std::string render_lines(const std::string& name, const std::vector<std::map<std::string, std::string>>& items) {
    std::string out;
    for (const auto& item : items) out += (out.empty() ? "" : "\n") + render_doc(name, item);
    return out;
}

namespace {

constexpr std::size_t comment_width = 100;

// text as comment lines of at most comment_width characters (a longer word stays whole on its
// line): first, then the words; indent before those of the continuation lines.
std::string wrap_words(const std::string& text, const std::string& first, const std::string& indent) {
    std::string out, line = first;
    bool empty = true;  // no word on line yet
    for (std::size_t start = 0; start < text.size();) {
        std::size_t end = text.find(' ', start);
        if (end == std::string::npos) end = text.size();
        const std::string word = text.substr(start, end - start);
        if (!empty && line.size() + word.size() + 1 > comment_width) {
            out += line + "\n";
            line = indent;
            empty = true;
        }
        line += (empty ? "" : " ") + word;
        empty = false;
        start = end + 1;
    }
    return out + line;
}

}  // namespace

std::string wrap_comment(const std::string& lines) {
    std::string out;
    for (std::size_t start = 0; start <= lines.size();) {
        std::size_t end = lines.find('\n', start);
        if (end == std::string::npos) end = lines.size();
        const std::string line = lines.substr(start, end - start);
        const std::size_t text = line.compare(0, 2, " *") == 0 ? line.find_first_not_of(' ', 2) : std::string::npos;
        if (text == std::string::npos || text == 2) throw std::logic_error("wrap_comment: not a comment line: " + line);
        const std::string first = line.substr(0, text);
        out += (start ? "\n" : "") + wrap_words(line.substr(text), first, text > 3 ? first + "  " : first);
        start = end + 1;
    }
    return out;
}

}  // namespace empcc
