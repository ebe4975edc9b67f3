// Fills the @KEY@ placeholders of an embedded template (templates/*.in): emit's own files and
// paragraphs, and the lines a caller renders for the paragraphs it describes (DocParagraph).
#pragma once
#include <map>
#include <string>
#include <vector>

namespace empcc {

// The template's text with every @KEY@ replaced by values[KEY]; a placeholder without a
// value is a generator error (NumericalError naming the template and the key).
std::string render_template(const std::string& name, const std::map<std::string, std::string>& values);

// A paragraph of the header (templates/doc/<name>.in) rendered, without the file's final line end.
std::string render_doc(const std::string& name, const std::map<std::string, std::string>& values);

// A list: templates/doc/<name>.in, a line template, rendered once per item, one line each.
std::string render_lines(const std::string& name, const std::vector<std::map<std::string, std::string>>& items);

// C comment lines (" * " then text) rewrapped at 100 columns, for text whose values make its
// length unknown. A line indented further (" *   text") is a list item: its continuation
// lines are indented two more.
std::string wrap_comment(const std::string& lines);

}  // namespace empcc
