#include "awquad/report/video.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "awquad/io/outputs.hpp"
#include "awquad/plot/palette.hpp"
#include "awquad/plot/process.hpp"
#include "awquad/plot/style.hpp"
#include "awquad/report/figures.hpp"
#include "awquad/report/geometry.hpp"
#include "awquad/report/number_format.hpp"
#include "awquad/report/playback.hpp"
#include "awquad/report/tool_log.hpp"

namespace awquad::report {

namespace {

/// Numbers in the files gnuplot reads (number_format.hpp).
std::string num(double v) { return data_number(v); }

/// Every case's path (x y z), thinned to a thousandth of the view's diagonal.
std::string paths_file(const std::vector<sim::RunResult>& runs, double diag) {
  std::string paths;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (runs[i].trace.empty()) continue;
    if (!paths.empty()) paths += "\n\n";
    paths += fmt::format("# case {}: x y z\n", i + 1);
    for (std::size_t k : path_rows(runs[i].trace, 1e-3 * diag))
      paths += fmt::format("{} {} {}\n", num(runs[i].trace[k].x), num(runs[i].trace[k].y), num(runs[i].trace[k].z));
  }
  return paths;
}

/// The per-frame data files of the focus case: frames.dat (t x y z w1..w4), and one block per
/// frame of arms.dat, rotors.dat and sensed.dat.
struct FrameFiles {
  std::string frames, arms, rotors, sensed;
};
FrameFiles frame_files(const PlaybackFrames& pf, const PlaybackCase& c, double glyph) {
  FrameFiles f;
  f.frames = "# t x y z w1 w2 w3 w4 per frame\n";
  for (std::size_t k = 0; k < c.p_W.size(); ++k) {
    const Vec3& p = c.p_W[k];
    f.frames +=
        fmt::format("{} {} {} {} {} {} {} {}\n", num(pf.t[k]), num(p.x()), num(p.y()), num(p.z()),
                    num(c.w[k][0]), num(c.w[k][1]), num(c.w[k][2]), num(c.w[k][3]));
    auto at = [&](int m) { return p + glyph * c.rotors_W[k][m]; };
    const Vec3 q[4] = {at(0), at(1), at(2), at(3)};
    f.arms += fmt::format("{}# frame {}: arms 1-3 and 2-4\n", k ? "\n\n" : "", k);
    for (const Vec3* v : {&q[0], &p, &q[2]})
      f.arms += fmt::format("{} {} {}\n", num(v->x()), num(v->y()), num(v->z()));
    f.arms += "NaN NaN NaN\n";  // breaks the line between the two arms
    for (const Vec3* v : {&q[1], &p, &q[3]})
      f.arms += fmt::format("{} {} {}\n", num(v->x()), num(v->y()), num(v->z()));
    f.rotors += fmt::format("{}# frame {}: rotor x y z, number\n", k ? "\n\n" : "", k);
    for (int m = 0; m < 4; ++m)
      f.rotors += fmt::format("{} {} {} {}\n", num(q[m].x()), num(q[m].y()), num(q[m].z()), m + 1);
    // One block per frame (a frame without hits holds one NaN point, so `index k` stays k).
    f.sensed += fmt::format("{}# frame {}: sensed points x y z\n", k ? "\n\n" : "", k);
    for (const Vec3& v : c.sensed_W[k])
      f.sensed += fmt::format("{} {} {}\n", num(v.x()), num(v.y()), num(v.z()));
    if (c.sensed_W[k].empty()) f.sensed += "NaN NaN NaN\n";
  }
  return f;
}

/// The obstacles' wireframes in the view box (x y z, a polyline per block).
std::string wire_file(const sim::Scenario& sc, const Box3& vb) {
  std::string wire = "# obstacle wireframes: x y z\n";
  for (const auto& o : sc.obstacles)
    for (const auto& line : wireframe(o, vb)) {
      for (const Vec3& p : line) wire += fmt::format("{} {} {}\n", num(p.x()), num(p.y()), num(p.z()));
      wire += "\n";
    }
  wire += "NaN NaN NaN\n";
  return wire;
}

/// frames.gp: one PNG per frame, the scene (as Fig. 2) beside the rotor-speed bars.
std::string frames_script(const VideoRequest& req, const sim::Scenario& sc,
                          const PlaybackFrames& pf, const PlaybackCase& c, const Box3& vb, int fi) {
  const double dpi = 150.0;
  std::string s = "# awquad --video: one PNG per frame of the playback (docs/report.md).\n";
  s += plot::gnuplot_style({req.width_px / dpi, req.height_px / dpi}, "png");
  s += fmt::format("png_dpi = {}\nfontsize = 9\nfmt = 'png'\n", num(dpi));
  s += plot::gnuplot_terminals("");
  s += fmt::format("n = {}; dt = {}; wmax = {}\n", c.p_W.size(), num(pf.frame_dt_s),
                   num(sc.vehicle.rotor_speed_max));
  s += fmt::format("x0 = {}; x1 = {}; y0 = {}; y1 = {}; alt0 = {}; alt1 = {}\n", num(vb.lo.x()),
                   num(vb.hi.x()), num(vb.lo.y()), num(vb.hi.y()), num(-vb.hi.z()), num(-vb.lo.z()));
  s += fmt::format("path_colour = '{}'\n", plot::case_colour(static_cast<std::size_t>(fi)));
  s += fmt::format("set linetype 11 lc rgb '{}'; set linetype 12 lc rgb '{}'\n",
                   plot::kRotorColours[0], plot::kRotorColours[1]);
  s += fmt::format("set linetype 13 lc rgb '{}'; set linetype 14 lc rgb '{}'\n",
                   plot::kRotorColours[2], plot::kRotorColours[3]);
  s += "do for [k=0:n-1] {\n"
       "  set output sprintf('frame_%05d.png', k)\n"
       "  set multiplot\n"
       "  # The scene: axes (y, x, altitude -z) as in Fig. 2\n"
       "  set origin 0.02, 0; set size 0.64, 1\n"
       "  set xrange [y0:y1]; set yrange [x0:x1]; set zrange [alt0:alt1]; set xyplane at alt0\n"
       "  set view 62, 32, 1.25; set view equal xyz\n"
       "  set xtics auto out nomirror; set ytics auto out nomirror; set ztics auto out nomirror\n"
       "  set xlabel 'y [m]'; set ylabel 'x [m]'; set zlabel 'altitude −z [m]' rotate parallel\n"
       "  set border 31 lw 0.5; set grid x y z vertical; unset key\n"
       "  set label 1 sprintf('t = %.2f s', k*dt) at screen 0.03, screen 0.93 font ',10'\n"
       "  splot 'wire.dat' using 2:1:(-$3) with lines lw 0.3 dt 1 lc rgb '#8a9099', \\\n"
       "        'paths.dat' using 2:1:(-$3) with lines lw 0.6 dt 1 lc rgb '#c8c8c8', \\\n"
       "        'frames.dat' every ::0::k using 3:2:(-$4) with lines lw 1.5 dt 1 lc rgb path_colour, \\\n"
       "        'sensed.dat' index k using 2:1:(-$3) with points pt 7 ps 0.35 lc rgb '#d35400', \\\n"
       "        'arms.dat' index k using 2:1:(-$3) with lines lw 2.0 dt 1 lc rgb 'black', \\\n"
       "        'rotors.dat' index k using 2:1:(-$3):($4 + 10) with points pt 7 ps 0.7 lc variable\n"
       "  unset label 1\n"
       "  # The rotor speeds\n"
       "  set origin 0.68, 0.05; set size 0.31, 0.9\n"
       "  set xrange [0.4:4.6]; set yrange [0:1.15*wmax]; set xyplane relative 0\n"
       "  set xtics ('ω_1' 1, 'ω_2' 2, 'ω_3' 3, 'ω_4' 4) scale 0 nomirror; set ytics auto in mirror\n"
       "  set xlabel ''; set ylabel 'rotor speed [rad/s]'; set grid noxtics ytics\n"
       "  set boxwidth 0.7; set style fill solid 1.0 noborder\n"
       "  set label 2 'ω_{max}' at 4.55, wmax right offset 0, 0.6 font ',8'\n"
       "  plot for [m=1:4] 'frames.dat' every ::k::k using (m):(column(4 + m)):(m + 10) with boxes lc variable notitle, \\\n"
       "       wmax with lines ls 9 notitle\n"
       "  unset label 2\n"
       "  unset multiplot\n"
       "  unset output\n"
       "}\n";
  return s;
}

/// A directory of awquad's own: removed if a killed run left it (a link there is removed, not
/// followed), then made afresh (mkdir fails if anything took its name meanwhile). Returns what
/// went wrong, "" when it is made.
std::string make_scratch_dir(const std::string& work_dir, const std::string& dir) {
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  io::make_directories(work_dir);
  if (!std::filesystem::create_directory(dir, ec) || ec)
    return fmt::format("cannot make the scratch directory {}: {}", dir,
                       ec ? ec.message() : std::string("it exists"));
  return "";
}

/// Runs ffmpeg on the frames in `dir`, writing dir/video.mp4. Returns what went wrong, "" when
/// the file is there.
std::string encode_frames(const VideoRequest& req, const std::string& dir) {
  const std::string tmp = dir + "/video.mp4";
  // Bit-exact flags and no metadata: the same frames give the same file.
  const std::vector<std::string> args = {
      "-hide_banner", "-loglevel", "error", "-nostdin", "-y", "-framerate", std::to_string(req.fps),
      "-i", "frame_%05d.png", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-preset", "medium",
      "-fflags", "+bitexact", "-flags:v", "+bitexact", "-map_metadata", "-1", "-movflags", "+faststart",
      "video.mp4"};
  const int rc_ff = plot::run_processes({{req.ffmpeg, args, dir, dir + "/ffmpeg.log"}}, 1)[0];
  std::error_code ec;
  if (rc_ff != 0 || !std::filesystem::is_regular_file(std::filesystem::symlink_status(tmp, ec)))
    return fmt::format("ffmpeg failed (exit status {}){}", rc_ff, log_tail(dir + "/ffmpeg.log"));
  return "";
}

}  // namespace

VideoOutcome write_video(const VideoRequest& req, const sim::Scenario& sc,
                         const std::vector<sim::RunResult>& runs) {
  VideoOutcome out;
  const int fi = focus_case(runs);
  if (fi < 0 || runs[fi].trace.empty()) {
    out.message = "no trace to play back";
    return out;
  }
  const double t_end = runs[fi].trace.back().t;
  out.speedup = std::max(1.0, t_end / req.max_duration_s);
  const double frame_dt = out.speedup / req.fps;
  const std::vector<sim::RunResult> one = {runs[fi]};
  const PlaybackFrames pf = playback_frames(one, sc, frame_dt, 100000);
  const auto& c = pf.cases[0];
  const Box3 vb = view_box(sc, runs);
  const double glyph =
      std::max(1.0, 0.045 * (vb.hi - vb.lo).norm() / std::max(sc.vehicle.arm_length_m, 1e-3));

  // The video goes to a user-named file: a directory or special file there is refused before
  // any frame is drawn (the command line checks it before the runs too).
  if (const std::string kind = io::detail::unreplaceable_kind(req.mp4_path); !kind.empty()) {
    out.message =
        fmt::format("{} is {}; awquad writes the video only to a regular file", req.mp4_path, kind);
    return out;
  }
  const std::string dir = req.work_dir + "/.video-frames";
  if (out.message = make_scratch_dir(req.work_dir, dir); !out.message.empty()) return out;
  struct RemoveAtEnd {
    std::string dir;
    ~RemoveAtEnd() {
      std::error_code e;
      std::filesystem::remove_all(dir, e);
    }
  } const remove_at_end{dir};
  // Data: every case's path, the frames (t x y z w1..w4), the arms and rotors per frame.
  const FrameFiles f = frame_files(pf, c, glyph);
  io::write_file_atomic(dir + "/paths.dat", paths_file(runs, (vb.hi - vb.lo).norm()));
  io::write_file_atomic(dir + "/frames.dat", f.frames);
  io::write_file_atomic(dir + "/arms.dat", f.arms);
  io::write_file_atomic(dir + "/rotors.dat", f.rotors);
  io::write_file_atomic(dir + "/sensed.dat", f.sensed);
  io::write_file_atomic(dir + "/wire.dat", wire_file(sc, vb));
  io::write_file_atomic(dir + "/frames.gp", frames_script(req, sc, pf, c, vb, fi));

  const int rc_gp =
      plot::run_processes({{req.gnuplot, {"frames.gp"}, dir, dir + "/gnuplot.log"}}, 1)[0];
  if (rc_gp != 0 || !std::filesystem::exists(dir + "/frame_00000.png")) {
    out.message = fmt::format("gnuplot failed drawing the frames (exit status {}){}", rc_gp,
                              log_tail(dir + "/gnuplot.log"));
    return out;
  }
  // ffmpeg writes into the scratch directory; the finished file is moved to the user's path
  // as io::write_file_atomic does (never through a link, never over a special file).
  if (out.message = encode_frames(req, dir); !out.message.empty()) return out;
  try {
    io::install_file(dir + "/video.mp4", req.mp4_path);
  } catch (const io::OutputError& e) {
    out.message = fmt::format("could not move the video into place: {}", e.what());
    return out;
  }
  out.written = true;
  out.frames = static_cast<int>(c.p_W.size());
  out.duration_s = static_cast<double>(out.frames) / req.fps;
  out.message = fmt::format("video: {} ({} frames, {:.1f} s at {} fps; {:g}x the flight's speed)",
                            req.mp4_path, out.frames, out.duration_s, req.fps, out.speedup);
  return out;
}

}  // namespace awquad::report
