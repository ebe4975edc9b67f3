#include "emit/render.hpp"

#include "emit/embedded_files.hpp"
#include "core/error.hpp"

#include <regex>

namespace empcc {

std::string render_template(const std::string& name, const std::map<std::string, std::string>& values) {
    const std::string& text = embedded_file(name);
    std::string out;
    std::size_t pos = 0;
    static const std::regex placeholder("@([A-Z_]+)@");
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

}  // namespace empcc
