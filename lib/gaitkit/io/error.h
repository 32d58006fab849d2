#pragma once
// Error classes shared by every tool. The exit-code contract (DEVELOPERS.md):
//   InputError      -> exit 2 (bad input or usage; message names file and JSON path)
//   NumericalError  -> exit 3 (singular QP, infeasible bounds, non-converged fit, ...)
#include <stdexcept>
#include <string>

namespace gaitkit {

/// Bad input: the message is one line, "<file>: <json path>: <what was expected>".
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A numerical failure of a well-formed problem: the message says which.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace gaitkit
