#pragma once
/// @file The flight played back: the trace sampled at a fixed frame rate, with the vehicle's
/// pose as the positions of its rotors and what its range sensor sees from there.
/// report.html's playback and `--video` both draw from these frames. World frame W, z down.
#include <array>
#include <vector>

#include "awquad/sim/closed_loop.hpp"

namespace awquad::report {

struct PlaybackCase {
  std::vector<Vec3> p_W;                   ///< position per frame [m]
  /// Rotor i's offset from p_W per frame, in W [m]: the first four rotors (the report's
  /// vehicle glyph draws four arms, 1-3 and 2-4).
  std::vector<std::array<Vec3, 4>> rotors_W;
  std::vector<Vec4> w;                     ///< applied rotor speeds w1..w4 per frame [rad/s]
  std::vector<double> clearance_m;         ///< distance to the nearest obstacle surface [m]
  /// Sensed points per frame: the scenario's range sensor scanned from the recorded pose
  /// (position and Euler angles of the trace row), each hit p_W + R_WB h_B [m]. The trace does
  /// not record the scans, so these are recomputed, without the run's range noise.
  std::vector<std::vector<Vec3>> sensed_W;
};

struct PlaybackFrames {
  double frame_dt_s = 0.0;  ///< time between frames [s]
  std::vector<double> t;    ///< frame times [s], from 0
  std::vector<PlaybackCase> cases;  ///< one per run; empty when the run has no trace
};

/// Rotor offsets in W: each rotor's position_B (the vehicle's geometry, e.g. the paper's X
/// frame) turned by R_WB of the Euler angles Phi = (phi, theta, psi) [rad] [m].
/// Only the first four rotors are turned (rotors.size() >= 4).
std::array<Vec3, 4> rotor_offsets_W(const Vec3& Phi, const std::vector<model::Rotor>& rotors);

/// Frames every `frame_dt_s` from t = 0 to the end of the longest trace (at most `max_frames`:
/// frame_dt_s grows to keep that). A run that ended earlier holds its last row. The vehicle's
/// geometry, the obstacles and the sensor are the scenario's.
PlaybackFrames playback_frames(const std::vector<sim::RunResult>& runs, const sim::Scenario& sc,
                               double frame_dt_s, std::size_t max_frames);

}  // namespace awquad::report
