#include "core/error.hpp"

namespace empcc {

void raise_input(const std::string& what) { throw InputError(what); }
void raise_numerical(const std::string& what) { throw NumericalError(what); }
void raise_logic(const std::string& what) { throw std::logic_error(what); }

}  // namespace empcc
