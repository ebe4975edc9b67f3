// Error types shared by every pipeline stage.
#pragma once
#include <stdexcept>
#include <string>

namespace empcc {

// Bad user input (a problem, partition or controller file, an output path). The message names
// the offending field and value; the CLI turns it into exit code 2.
class InputError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// A bad option value: a command-line number or choice out of its range or of the wrong form,
// options that exclude each other, a required one missing (or the same through the library's
// option structs). A usage error, exit code 1; an InputError, so that callers treating all bad
// input as one case still do.
class OptionError : public InputError {
  public:
    using InputError::InputError;
};

// A numerical stage failed (solver did not converge, problem infeasible, ...).
// The CLI turns it into exit code 3.
class NumericalError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// A stage stopped at a limit the caller set (a solve's time limit): the result is not wrong,
// it is too large for the limit. A NumericalError to the CLI.
class LimitReached : public NumericalError {
  public:
    using NumericalError::NumericalError;
};

// No input sequence satisfies the constraints at this parameter: a property of the problem,
// not a solver failure (exit code 3 all the same: there is no answer).
class Infeasible : public NumericalError {
  public:
    using NumericalError::NumericalError;
};

// The limit was on the controller's table bytes (GenerateOptions::max_table_bytes).
class TablesTooLarge : public LimitReached {
  public:
    using LimitReached::LimitReached;
};

// An InputError, NumericalError or std::logic_error raised: the one way for code that is also
// compiled without exceptions (the browser console's plant, targets/wasm/plant.cpp, which
// defines these to trap) to report a failure. core/error.cpp throws.
[[noreturn]] void raise_input(const std::string& what);
[[noreturn]] void raise_numerical(const std::string& what);
[[noreturn]] void raise_logic(const std::string& what);

}  // namespace empcc
