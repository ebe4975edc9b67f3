// Internal: fills the @KEY@ placeholders of an embedded template (templates/*.in).
#pragma once
#include <map>
#include <string>

namespace empcc {

// The template's text with every @KEY@ replaced by values[KEY]; a placeholder without a
// value is a generator error (NumericalError naming the template and the key).
std::string render_template(const std::string& name, const std::map<std::string, std::string>& values);

// A paragraph of the header (templates/doc/<name>.in) rendered, without the file's final line end.
std::string render_doc(const std::string& name, const std::map<std::string, std::string>& values);

}  // namespace empcc
