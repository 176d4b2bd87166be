// Runs 1 s of the paper's case 3 through an installed awquad (awquad::sim, awquad::io) and
// prints its summary.json; exits 0 when the run has its 1001 control steps.
#include <iostream>

#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/version.hpp"

int main() {
  const awquad::sim::Scenario sc = awquad::io::paper_scenario({{"simulation.duration", "1.0"}});
  const awquad::sim::RunResult r = awquad::sim::run_case(sc, sc.cases.at(2));
  std::cout << "awquad " << awquad::kVersion << "\n" << awquad::io::summary_json(sc, {r});
  return r.metrics.control_steps == 1001 ? 0 : 1;
}
