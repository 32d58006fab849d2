#pragma once
// The exceptions of gaitkit and what a tool makes of them: the one place that lists them.
//
//   exception            meaning                                         exit  stderr
//   InputError           bad input or usage: a document, a log, a value   2    "<tool>: <msg>"
//                        a caller passed (a precondition of the
//                        library that the input broke)
//   NumericalError       a well-formed problem failed numerically:        3    "<tool>: numerical failure: <msg>"
//                        singular QP, infeasible bounds, non-converged
//                        fit; the message says which
//   InfeasibleError      (a NumericalError) the result is physically         3    "<tool>: infeasible: <msg>"
//                        impossible and the user asked for --strict
//                        (sim/feasibility.h)
//   io::BrokenPipe       the reader of standard output went away          0    nothing
//                        (`| head`)
//   anything else        a bug in gaitkit                                 1    "<tool>: internal error: <msg>"
//
// InputError has two kinds, both exit 2: FlagError, an InputError already attributed to a
// command-line flag by io::for_flag, and react::WeightsError, the placement weights a
// caller passed (PlacementOptions::weights), so that a tool can name its flag for them.
//
// Messages of the library speak of the domain ("t = 20 s is outside the walk [0, 8.5)",
// "plan.json: /steps/3/yaw: expected number"), never of command-line flags, which the
// library does not have: a tool that passes a flag's value adds the flag's name when it
// reports (io::for_flag in cli.h). Messages are one line.
#include <stdexcept>
#include <string>

namespace gaitkit {

/// Bad input: the message is one line, "<file>: <json path>: <what was expected>", or for a
/// value that came from no file, what is wrong with it in the words of the domain.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An InputError attributed to a command-line flag: "FLAG: message" (io::for_flag).
class FlagError : public InputError {
 public:
  using InputError::InputError;
};

/// A numerical failure of a well-formed problem: the message says which.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A result that is physically impossible (ZMP off the soles, crossing feet, out of reach)
/// where the user asked for feasible results only (--strict): exit 3, no output.
class InfeasibleError : public NumericalError {
 public:
  using NumericalError::NumericalError;
};

}  // namespace gaitkit
