#pragma once
// The command-line conventions of the tools, over CLI11 (header-only: only the tools
// include it, and only they link CLI11):
//   - every tool has --version and shows the default of every option in its --help;
//   - a usage error is one line "TOOL: message" on stderr and exit 2 (kExitInput);
//   - number options say what is wrong in words ("--dt: 'abc' is not a number",
//     "--dt: expected a number > 0, got 0"), not CLI11's range text.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "gaitkit/io/cli.h"
#include "gaitkit/io/text.h"
#include "gaitkit/io/version.h"

namespace gaitkit::io::cli {

namespace detail {

/// A validator of one number: `ok` says whether the value is allowed, `expected` what is.
template <class Ok>
CLI::Validator number_check(Ok ok, std::string expected, bool integer) {
  return CLI::Validator(
      [ok, expected, integer](std::string& s) -> std::string {
        const std::optional<double> v = parse_number(s);
        if (!v) return "'" + s + "' is not a number";
        if ((integer && std::floor(*v) != *v) || !ok(*v)) return "expected " + expected + ", got " + s;
        return "";
      },
      "", "");
}

}  // namespace detail

/// Any finite number.
inline CLI::Validator number() {
  return detail::number_check([](double) { return true; }, "a number", false);
}
/// A number > 0.
inline CLI::Validator positive() {
  return detail::number_check([](double v) { return v > 0; }, "a number > 0", false);
}
/// A number >= 0.
inline CLI::Validator non_negative() {
  return detail::number_check([](double v) { return v >= 0; }, "a number >= 0", false);
}
/// An integer >= lo (`why`, when given, is appended in parentheses to the message).
inline CLI::Validator integer_at_least(long long lo, const std::string& why = "") {
  return detail::number_check([lo](double v) { return v >= double(lo) && v <= 9.0e18; },
                              "an integer >= " + std::to_string(lo) + (why.empty() ? "" : " (" + why + ")"), true);
}

/// Names the app `tool` (for its usage line), adds --version and shows the defaults of the
/// options declared after this call in --help.
inline void setup(CLI::App& app, const std::string& tool) {
  app.name(tool);
  app.set_version_flag("--version", tool + " (gaitkit) " + version_string(), "print the version and exit");
  app.set_help_flag("-h,--help", "print this help and exit");
  app.option_defaults()->always_capture_default();
}

/// Parses the command line. nullopt: go on; otherwise the exit code to return: 0 after
/// --help or --version (printed to stdout), kExitInput after a usage error (one line
/// "TOOL: message" on stderr).
inline std::optional<int> parse(CLI::App& app, int argc, char** argv) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))  // `gait-sim run --version` too
    if (!sub->get_option_no_throw("--version"))
      sub->set_version_flag("--version", app.get_name() + " (gaitkit) " + version_string(), "print the version and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "%s: %s\n", app.get_name().c_str(), e.what());
    return kExitInput;
  }
  return std::nullopt;
}

}  // namespace gaitkit::io::cli
