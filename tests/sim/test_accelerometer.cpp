// The ideal accelerometer reads the plant's own acceleration, drag and rotor dynamics
// included: with drag and rotor lag on, StepView::accel_meas_W at t_k equals the forward
// difference of the true velocity over the period (the plant holds the rotors' thrust of t_k
// over it), far closer than the drag it must contain. (The re-derivation from eq. (3) with the
// applied thrust and no drag, the old reading, misses the drag and the rotor lag.)
#include <gtest/gtest.h>

#include "awquad/io/scenario_file.hpp"
#include "awquad/sim/closed_loop.hpp"

namespace awquad::sim {
namespace {

struct Recorder final : StepObserver {
  std::vector<Vec3> v_W, accel_W;
  void on_step(const StepView& v) override {
    v_W.push_back(v.x.v_W);
    accel_W.push_back(v.accel_meas_W);
  }
};

TEST(Accelerometer, ReadsThePlantsDerivativeWithDragAndRotorLag) {
  const Scenario sc = io::paper_scenario({{"simulation.duration", "3.0"},
                                          {"drag.linear", "[0.3, 0.3, 0.2]"},
                                          {"drag.quadratic", "[0.1, 0.1, 0.1]"},
                                          {"rotor.time_constant", "0.03"},
                                          {"controller.measured_acceleration", "true"}});
  ASSERT_EQ(sc.simulation.substeps(), 1);
  const double dt = sc.simulation.control_dt();
  for (const CaseSpec& cs : sc.cases) {
    ClosedLoop loop(sc, cs);
    Recorder rec;
    loop.add_observer(rec);
    loop.run();
    ASSERT_GT(rec.v_W.size(), 100u);
    double worst = 0.0, drag_max = 0.0;
    for (std::size_t k = 1; k + 1 < rec.v_W.size(); ++k) {
      const Vec3 fd = (rec.v_W[k + 1] - rec.v_W[k]) / dt;
      worst = std::max(worst, (rec.accel_W[k] - fd).norm());
      const Vec3 v = rec.v_W[k];
      drag_max = std::max(drag_max, (0.3 * v.cwiseAbs() + 0.1 * v.cwiseProduct(v)).norm() / sc.vehicle.mass_kg);
    }
    RecordProperty(cs.name + "_worst_mismatch_m_s2", std::to_string(worst));
    EXPECT_GT(drag_max, 0.3) << cs.name << ": the run should be fast enough for drag to matter";
    EXPECT_LT(worst, 0.05) << cs.name << ": accelerometer vs forward difference of v";
  }
}

}  // namespace
}  // namespace awquad::sim
