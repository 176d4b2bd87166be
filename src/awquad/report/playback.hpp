#pragma once
/// @file The flight played back: the trace sampled at a fixed frame rate, with the vehicle's
/// pose as the positions of its four rotors. report.html's playback and `--video` both draw
/// from these frames. World frame W, z down.
#include <array>
#include <vector>

#include "awquad/sim/closed_loop.hpp"

namespace awquad::report {

struct PlaybackCase {
  std::vector<Vec3> p_W;                   ///< position per frame [m]
  std::vector<std::array<Vec3, 4>> rotors_W;  ///< rotor i's offset from p_W per frame, in W [m]
  std::vector<Vec4> w;                     ///< applied rotor speeds w1..w4 per frame [rad/s]
  std::vector<double> clearance_m;         ///< distance to the nearest obstacle surface [m]
};

struct PlaybackFrames {
  double frame_dt_s = 0.0;  ///< time between frames [s]
  std::vector<double> t;    ///< frame times [s], from 0
  std::vector<PlaybackCase> cases;  ///< one per run; empty when the run has no trace
};

/// Rotor offsets in W of the X frame (rotor 1 front left, 2 front right, 3 rear right, 4 rear
/// left: body (±l, ±l, 0), the signs of the mixer's rows) turned by R_WB of the Euler angles
/// Phi = (phi, theta, psi) [rad]; `arm_m` is l, the per-axis arm [m].
std::array<Vec3, 4> rotor_offsets_W(const Vec3& Phi, double arm_m);

/// Frames every `frame_dt_s` from t = 0 to the end of the longest trace (at most `max_frames`:
/// frame_dt_s grows to keep that). A run that ended earlier holds its last row.
PlaybackFrames playback_frames(const std::vector<sim::RunResult>& runs, double arm_m,
                               double frame_dt_s, std::size_t max_frames);

}  // namespace awquad::report
