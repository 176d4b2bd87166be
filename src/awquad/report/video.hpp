#pragma once
/// @file `--video FILE.mp4`: the playback of report.html as a video. gnuplot draws one PNG per
/// frame (the 3D scene with the vehicle and the rotor speeds) in a scratch folder inside the
/// output directory, ffmpeg joins them (H.264, 25 frames per second); the folder is removed.
/// docs/report.md describes it.
#include <string>
#include <vector>

#include "awquad/sim/closed_loop.hpp"

namespace awquad::report {

struct VideoRequest {
  std::string work_dir;  ///< the scratch folder (work_dir/.video-frames) goes here
  std::string mp4_path;  ///< the video to write (replaced as a whole)
  std::string gnuplot;   ///< executable paths, both required
  std::string ffmpeg;
  int fps = 25;                   ///< frames per second of video
  double max_duration_s = 20.0;   ///< longer flights play faster, so the video lasts this long
  int width_px = 960, height_px = 540;
};

struct VideoOutcome {
  bool written = false;
  int frames = 0;
  double duration_s = 0.0;  ///< of the video [s]
  double speedup = 1.0;     ///< flight seconds per video second
  std::string message;      ///< what was written, or why not
};

/// Draws the frames of the case shown in Figs. 6-7 (focus_case()) over every case's path.
VideoOutcome write_video(const VideoRequest& req, const sim::Scenario& sc,
                         const std::vector<sim::RunResult>& runs);

}  // namespace awquad::report
