// Links awquad::sim alone (no io, no design): the simulation core builds and runs without the
// SDP solver. Runs the paper scenario's AWC case for 0.5 s; exit 0 when it timed out cleanly.
#include <cstdio>

#include "awquad/sim/closed_loop.hpp"

int main() {
  awquad::sim::Scenario sc;
  sc.simulation.duration_s = 0.5;
  sc.validate();
  awquad::sim::ClosedLoop loop(sc, sc.cases[2]);
  const awquad::sim::RunMetrics& m = loop.run();
  std::printf("%ld steps, %s\n", m.control_steps, awquad::sim::to_string(m.outcome));
  return m.outcome == awquad::sim::Outcome::Timeout && m.control_steps == 501 ? 0 : 1;
}
