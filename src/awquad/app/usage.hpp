#pragma once
/// @file Command-line usage errors as awquad prints them: "awquad: error: ...", exit status 2,
/// with a suggestion for a mistyped command or option (CLI11's own messages otherwise).
#include <CLI/CLI.hpp>
#include <string>

namespace awquad::app {

/// The message (without the "awquad: error: " prefix) and a hint for a parse error of app,
/// e.g. "unknown command 'papr'; did you mean 'paper'?" or "unknown option '--otu' for
/// 'awquad run'; did you mean '--out'?".
struct UsageError {
  std::string message;
  std::string hint;  ///< e.g. "Run 'awquad run --help' for its options."
};
UsageError usage_error(CLI::App& app, const CLI::ParseError& e);

/// Help texts show the default of every option (CLI11 captures them when options are added):
/// removes the empty ones ("[]" of a list) that would only clutter the help.
void drop_empty_defaults(CLI::App& app);

}  // namespace awquad::app
