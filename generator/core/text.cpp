#include "core/text.hpp"

#include "core/error.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string_view>

namespace empcc {

std::string hex_byte(char c) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned char>(c));
    return buf;
}

std::string c_string_text(const std::string& s) {
    std::string out;
    for (const char c : s) {
        if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\' && c != '?' && c != ':') {
            out += c;
            continue;
        }
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\%03o", static_cast<unsigned>(static_cast<unsigned char>(c)));
        out += buf;
    }
    return out;
}

std::string exact_text(double v) {
    char buf[48];
    if (v == std::floor(v) && std::abs(v) < 1e15) {
        std::snprintf(buf, sizeof buf, "%.0f", v);
        return buf;
    }
    for (int digits = 1; digits <= 17; ++digits) {
        std::snprintf(buf, sizeof buf, "%.*g", digits, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

std::string c_comment_text(const std::string& s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        const char prev = i > 0 ? s[i - 1] : '\0';
        if (control_byte(s[i]) || c >= 0x80 || c == ':')
            out += hex_byte(s[i]);
        else if (c == '\\')
            out += "\\\\";
        else if (c == '/' && (i == 0 || prev == '*'))
            out += "\\/";
        else if (c == '*' && (prev == '/' || i + 1 == s.size()))
            out += "\\*";
        else if (c == '?' && prev == '?')
            out += "\\?";
        else
            out += static_cast<char>(c);
    }
    return out;
}

std::string markdown_text(const std::string& s) {
    std::string out;
    for (const char c : s) {
        if (control_byte(c))
            out += hex_byte(c);
        else if (c == '<')
            out += "&lt;";
        else if (std::string_view("|\\[]()!`*_").find(c) != std::string_view::npos)
            out += std::string("\\") + c;
        else
            out += c;
    }
    return out;
}

std::string csv_field(const std::string& s) {
    // A spreadsheet opening the CSV takes a cell starting with one of these for a formula (which
    // can fetch or run things): a leading quote makes it text.
    const std::string text = !s.empty() && std::string_view("=+-@").find(s[0]) != std::string_view::npos ? "'" + s : s;
    if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
    std::string out = "\"";
    for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

std::string prefix_guard(const std::string& prefix) {
    std::string s = prefix;
    for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

std::string define_string(const std::string& text, const std::string& name) {
    const std::string head = "#define " + name + " \"";
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
        if (line.compare(0, head.size(), head) == 0 && line.size() > head.size() && line.back() == '"')
            return line.substr(head.size(), line.size() - head.size() - 1);
    return {};
}

std::string define_value(const std::string& text, const std::string& name) {
    const std::string head = "#define " + name + " ";
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
        if (line.compare(0, head.size(), head) == 0)
            return line.substr(head.size(), line.find(' ', head.size()) - head.size());
    return {};
}

std::vector<double> define_list(const std::string& text, const std::string& name, const std::string& what) {
    const std::string head = "#define " + name + " ";
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
        if (line.compare(0, head.size(), head) != 0) continue;
        std::vector<double> out;
        std::istringstream entries(line.substr(head.size(), line.find("/*", head.size()) - head.size()));
        for (std::string e; std::getline(entries, e, ',');) {
            const std::size_t a = e.find_first_not_of(' '), b = e.find_last_not_of(' ');
            std::string v = a == std::string::npos ? "" : e.substr(a, b - a + 1);
            if (!v.empty() && v.back() == 'f') v.pop_back();
            char* end = nullptr;
            const double x = v.empty() ? 0 : std::strtod(v.c_str(), &end);
            const bool number = !v.empty() && end == v.c_str() + v.size() &&
                                v.find_first_not_of("0123456789.eE+-") == std::string::npos;
            if (!number)
                throw InputError(what + ": " + name + ": entry " + std::to_string(out.size()) + " is not a number");
            out.push_back(x);
        }
        return out;
    }
    return {};
}

}  // namespace empcc
