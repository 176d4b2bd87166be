// The awquad CLI with one more controller: registers the example's "cascaded_pid", then runs
// awquad's own command line (awquad::app::run_cli), so every command (run, compare, sweep...)
// can fly a scenario that names it.
#include "awquad/app/commands.hpp"
#include "cascaded_pid_controller.hpp"

int main(int argc, char** argv) {
  example::register_cascaded_pid();
  return awquad::app::run_cli(argc, argv);
}
