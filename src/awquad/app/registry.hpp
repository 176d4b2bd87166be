#pragma once
/// @file How command modules plug into the awquad CLI.
///
/// Each module (core runs, design, report, study, ...) adds its subcommands to the CLI11 app
/// and one handler per subcommand. run_cli() parses, runs the handler of the parsed
/// subcommand, and maps exceptions to exit codes in one place:
///   0 success, 1 run-time failure (e.g. an output that cannot be written), 2 bad input/usage.
#include <CLI/CLI.hpp>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace awquad::app {

struct CommandRegistry {
  struct Entry {
    CLI::App* command;
    std::function<int()> handler;
  };
  std::vector<Entry> entries;
  void add(CLI::App* command, std::function<int()> handler) {
    entries.push_back({command, std::move(handler)});
  }
};

/// Set by SIGINT/SIGTERM (handlers installed once by run_cli; a second signal ends the process
/// at once). Long commands pass it as their stop request and keep no output when it is set.
const std::atomic<bool>& stop_flag();
/// The signal that set stop_flag() (0 if none).
int stop_signal();

/// While one is alive the command only reads and checks its input (a parse, a sample plan,
/// the validation of every sample, an LMI design): SIGINT/SIGTERM end the process at once with
/// status 1 and a message, since nothing is written yet and that work has no stop points.
/// end() (or the destructor) marks the start of the work that polls stop_flag().
class InputPhase {
 public:
  InputPhase();
  ~InputPhase();
  InputPhase(const InputPhase&) = delete;
  InputPhase& operator=(const InputPhase&) = delete;
  void end();

 private:
  bool ended_ = false;
};

/// CLI11 check of a directory option (--out): a non-empty path.
inline CLI::Validator non_empty_dir() {
  return CLI::Validator(
      [](std::string& s) {
        return s.empty() ? std::string("expected a directory, found an empty string") : std::string();
      },
      "");
}

/// paper, run, scenario, design (commands.cpp).
void register_core_commands(CLI::App& app, CommandRegistry& reg);
/// Further modules, in the order their commands appear in --help (modules.cpp).
std::vector<void (*)(CLI::App&, CommandRegistry&)> extra_command_modules();

}  // namespace awquad::app
