// Internal: text in messages and reports, and free text (file names, names from a file)
// escaped for the one kind of output it goes into. Each escaper is the only one for its target.
#pragma once
#include <Eigen/Dense>

#include <cstdio>
#include <string>
#include <vector>

namespace empcc {

// "1.5, -0.25, 3": a point in a message (9 significant digits, enough to reproduce it).
inline std::string join(const Eigen::VectorXd& v) {
    std::string out;
    char buf[32];
    for (Eigen::Index i = 0; i < v.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%s%.9g", i ? ", " : "", v(i));
        out += buf;
    }
    return out;
}

// A figure in a message or report: 3 significant digits.
inline std::string g3(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

// A byte that ends or breaks a line of text: below 0x20 (line breaks among them) or DEL.
inline bool control_byte(char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }

// A byte as \xHH, how every escaper below (and gnuplot_quote) shows what it cannot write.
std::string hex_byte(char c);

// s as text inside one line of a C block comment, whatever surrounds it there: printable ASCII
// only, \xHH for any other byte and for ':', \\ for a backslash, and a backslash before the '/'
// or '*' that would make "/*" or "*/" (or start with '/', end with '*') and before the second
// '?' of "??" (a trigraph). So it cannot end the comment, break the line, trip -Wcomment or
// -Wtrigraphs. ':' is escaped as defence in depth: the header's prose states the input hash
// after ": ", and a name cannot spell a line like it (empcc reads the hashes from the config
// header's #define lines, not from comments).
std::string c_comment_text(const std::string& s);

// s as the inside of a C string literal: printable ASCII as is but for '"', '\\', '?' (no
// trigraph) and ':' (as in c_comment_text: a name cannot spell the header's "...: <hash>"),
// which, like every other byte, are written as three-digit octal escapes (which, unlike \x,
// cannot run into the next character).
std::string c_string_text(const std::string& s);

// v in the shortest %g form that reads back exactly (counts below 1e15 without exponent).
std::string exact_text(double v);

// s as one line of Markdown, also inside a table cell: a backslash before '|' (a cell's end),
// '\\', '[', ']', '(', ')', '!', '`', '*' and '_' (so a name like "![x](https://...)" is not
// a remote image or link, nor code or emphasis), &lt; for '<' (no HTML), \xHH for control
// bytes (a line break would end the row).
std::string markdown_text(const std::string& s);

// s as one CSV field (RFC 4180): quoted, quotes doubled, when it holds ',', '"', CR or LF; a
// single quote before a leading '=', '+', '-' or '@' (a spreadsheet formula otherwise).
std::string csv_field(const std::string& s);

// A generated controller's prefix in upper case: its macros' and include guards' <PREFIX>.
std::string prefix_guard(const std::string& prefix);

// Generated C read back (the config headers' macros, which empcc's tools read as data, both
// where a controller is emitted and where a controller directory is loaded).
// The value of `#define NAME "..."` on a line of its own; "" if there is none. (Comment text
// cannot start a line with it: the emitter escapes names and keeps comments on ` * ` lines.)
std::string define_string(const std::string& text, const std::string& name);
// The value of `#define NAME value` on a line of its own, up to the next space (a number);
// "" if there is none.
std::string define_value(const std::string& text, const std::string& name);

// The values of `#define NAME v0, v1, ...` on a line of its own (an initialiser of C float or
// double literals, each with or without an f suffix; a comment may follow), in order; InputError naming `what`, NAME
// and the entry when one is not such a number. Empty when there is no such line.
std::vector<double> define_list(const std::string& text, const std::string& name, const std::string& what);

}  // namespace empcc
