#include "awquad/report/playback.hpp"

#include <algorithm>
#include <cmath>

#include "awquad/math/assert.hpp"
#include "awquad/math/rotation.hpp"
#include "awquad/world/range_sensor.hpp"
#include "awquad/world/world.hpp"

namespace awquad::report {

std::array<Vec3, 4> rotor_offsets_W(const Vec3& Phi, const std::vector<model::Rotor>& rotors) {
  AWQUAD_ASSERT(rotors.size() >= 4, "a vehicle has at least four rotors");
  const Mat3 R_WB = rotation_from_euler(Phi);
  std::array<Vec3, 4> out;
  for (int i = 0; i < 4; ++i) out[i] = R_WB * rotors[i].position_B;
  return out;
}

PlaybackFrames playback_frames(const std::vector<sim::RunResult>& runs, const sim::Scenario& sc,
                               double frame_dt_s, std::size_t max_frames) {
  PlaybackFrames f;
  const auto rotors = sc.vehicle.rotor_layout();
  const world::World world(sc.obstacles);
  const world::RangeSensor sensor(sc.sensor);
  std::vector<Vec3> hits_B;
  double t_end = 0.0;
  for (const auto& r : runs)
    if (!r.trace.empty()) t_end = std::max(t_end, r.trace.back().t);
  f.frame_dt_s = std::max(frame_dt_s, max_frames > 1 ? t_end / static_cast<double>(max_frames - 1) : t_end);
  if (!(f.frame_dt_s > 0.0)) f.frame_dt_s = 1.0;
  const auto n = static_cast<std::size_t>(std::floor(t_end / f.frame_dt_s + 1e-9)) + 1;
  for (std::size_t k = 0; k < n; ++k) f.t.push_back(static_cast<double>(k) * f.frame_dt_s);
  for (const auto& r : runs) {
    PlaybackCase c;
    const auto& tr = r.trace;
    std::size_t row = 0;
    for (std::size_t k = 0; k < n && !tr.empty(); ++k) {
      // The last row at or before the frame time (times are increasing).
      while (row + 1 < tr.size() && tr[row + 1].t <= f.t[k] + 1e-9) ++row;
      const auto& q = tr[row];
      c.p_W.emplace_back(q.x, q.y, q.z);
      const Vec3 p_W(q.x, q.y, q.z), Phi(q.phi, q.theta, q.psi);
      c.rotors_W.push_back(rotor_offsets_W(Phi, rotors));
      const Mat3 R_WB = rotation_from_euler(Phi);
      sensor.scan(world, p_W, R_WB, hits_B);
      std::vector<Vec3> sensed;
      sensed.reserve(hits_B.size());
      for (const Vec3& h_B : hits_B) sensed.push_back(p_W + R_WB * h_B);
      c.sensed_W.push_back(std::move(sensed));
      c.w.emplace_back(q.w1, q.w2, q.w3, q.w4);
      c.clearance_m.push_back(q.clearance);
    }
    f.cases.push_back(std::move(c));
  }
  return f;
}

}  // namespace awquad::report
