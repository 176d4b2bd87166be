#include "awquad/report/figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "awquad/io/escape.hpp"
#include "awquad/io/input_file.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/plot/palette.hpp"
#include "awquad/plot/process.hpp"
#include "awquad/plot/style.hpp"
#include "awquad/report/geometry.hpp"
#include "awquad/report/number_format.hpp"
#include "awquad/report/tool_log.hpp"
#include "awquad/version.hpp"

namespace awquad::report {

namespace {

using plot::ProcessSpec;
using plot::run_processes;
using Member = double sim::TraceRow::*;

using plot::case_colour;
using plot::kRotorColours;

/// Case i's dash pattern: solid, dashed, dash-dot, ... (the dotted one is kept for commands).
std::string case_dash(std::size_t i) { return plot::dash_pattern(i % (plot::kDashPatterns - 1)); }

/// How a run ended when it ended early: the terminal event a figure marks ("collision",
/// "flip", "divergence", "stall", "interruption"), or "" for an arrival or a timeout (the run
/// went on to its end, or stopped at the goal).
std::string terminal_event(const sim::RunResult& r) {
  switch (r.metrics.outcome) {
    case sim::Outcome::Collision: return "collision";
    case sim::Outcome::Flipped: return "flip";
    case sim::Outcome::Diverged: return "divergence";
    case sim::Outcome::Stalled: return "stall";
    case sim::Outcome::Interrupted: return "interruption";
    default: return "";
  }
}

/// True when the last row of the trace is the row of a terminal event: the state there is
/// recorded, but no control step ran (commands and applied speeds read 0). A figure holds the
/// values of the last control step there, which act until the event.
bool last_row_is_event(const sim::RunResult& r) {
  return !terminal_event(r).empty() && r.trace.size() >= 2;
}

/// Numbers in the files gnuplot reads (number_format.hpp).
std::string num(double v) { return data_number(v); }

std::optional<Member> column(const std::string& name) {
  for (const auto& c : sim::trace_columns())
    if (name == c.name) return c.member;
  return std::nullopt;
}

struct Job {
  FigureInfo info;
  plot::FigureSize size;
  /// User text (scenario and case names) the script prints, as gnuplot string variables
  /// (name, text): the only place a figure's script holds such text (see names_block()).
  std::vector<std::pair<std::string, std::string>> names;
  std::string setup;  ///< settings before the terminal loop
  std::string plot;   ///< plot commands, run once per format
  std::vector<std::pair<std::string, std::string>> data;  ///< file name, content
};

std::string formats_string(const ReportOptions& opt) {
  std::string s;
  for (auto f : opt.formats) s += (s.empty() ? "" : " ") + std::string(extension(f));
  return s;
}

/// The figure's user text as gnuplot string variables, each quoted by gp_quote() and printed
/// with `noenhanced` where it is used (so `_` and `^` in a name are not read as sub- and
/// superscripts). No user text goes anywhere else in a script, comments included.
std::string names_block(const Job& j) {
  if (j.names.empty()) return "";
  std::string s = "# Names from the scenario, printed as they are (noenhanced)\n";
  for (const auto& [var, text] : j.names) s += var + " = " + gp_quote(text) + "\n";
  return s;
}

std::string script_text(const Job& j, const ReportOptions& opt) {
  std::string files;
  for (const auto& d : j.data) files += (files.empty() ? "" : ", ") + d.first;
  std::string s;
  s += fmt::format("# {}.gp: a figure of an awquad run.\n", j.info.stem);
  s += fmt::format(
      "# Written by awquad {} (docs/report.md). Edit this file and re-run it in this folder:\n"
      "#   gnuplot {}.gp\n"
      "# Data beside it: {}.\n"
      "# Units SI; the world frame W is z down, so altitude is -z.\n\n",
      AWQUAD_VERSION, j.info.stem, files.empty() ? "none" : files);
  s += plot::gnuplot_style(j.size, formats_string(opt));
  s += fmt::format("stem = {}\n\n", gp_quote(j.info.stem));
  s += names_block(j);
  s += j.setup;
  s += "\ndo for [fmt in formats] {\n";
  s += plot::gnuplot_terminals("  ");
  s += "  set output stem.'.'.fmt\n";
  std::istringstream body(j.plot);
  for (std::string line; std::getline(body, line);) s += "  " + line + "\n";
  s += "  unset output\n}\n";
  return s;
}

struct Series {
  std::string name;  ///< the trace column
  Member member;
  /// Computed by the control step (commands, applied speeds, desired values): at the row of a
  /// terminal event, where no control step ran, the previous row's value is written.
  bool from_control = false;
};

/// The value of series s at row k as a figure draws it (see Series::from_control).
double series_value(const sim::RunResult& r, const Series& s, std::size_t k) {
  if (s.from_control && k + 1 == r.trace.size() && last_row_is_event(r)) return r.trace[k - 1].*(s.member);
  return r.trace[k].*(s.member);
}

/// A data file of time series, one index block per series (t, value), each decimated on its
/// own with M4 (first, last, min and max of each bucket of rows: exact on screen at up to
/// `buckets` pixels across).
std::string series_file(const sim::RunResult& r, const std::vector<Series>& series, int buckets,
                        const std::string& what) {
  const sim::Trace& t = r.trace;
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out,
                 "# {}: one block per series (gnuplot index i), columns t [s] and the value.\n"
                 "# Rows: {} (the full trace is <case>/trace.csv).\n",
                 io::gnuplot_comment(what),
                 buckets > 0 ? fmt::format("M4-decimated to {} buckets (first, last, min, max of "
                                           "each)", buckets)
                             : std::string("every recorded row"));
  for (std::size_t i = 0; i < series.size(); ++i) {
    std::string unit;
    for (const auto& c : sim::trace_columns())
      if (series[i].name == c.name) unit = c.unit;
    fmt::format_to(out, "{}# index {}: {} [{}]\n", i ? "\n\n" : "", i,
                   io::gnuplot_comment(series[i].name), unit);
    for (std::size_t k : m4_rows(t, {series[i].member}, buckets))
      fmt::format_to(out, "{} {}\n", num(t[k].t), num(series_value(r, series[i], k)));
  }
  return fmt::to_string(b);
}

bool gust_shown(const sim::Scenario& sc, double t_end) {
  const auto& w = sc.wind;
  return w.enabled && w.magnitude_N > 0.0 && w.t_start_s < t_end && w.t_end_s > w.t_start_s;
}

/// gnuplot settings shading the gust window on time axes (and gust_key() names it).
std::string gust_object(const sim::Scenario& sc, double t_end) {
  if (!gust_shown(sc, t_end)) return "";
  return fmt::format(
      "# The wind gust window, shaded (and in the legend as 'gust')\n"
      "gust_colour = '#e3e3e3'\n"
      "set object 1 rect from {}, graph 0 to {}, graph 1 behind fillcolor rgb gust_colour "
      "fillstyle solid 1.0 noborder\n",
      num(sc.wind.t_start_s), num(std::min(sc.wind.t_end_s, t_end)));
}

/// The legend entry of the shaded gust window (a filled sample), or "".
std::string gust_key(const sim::Scenario& sc, double t_end) {
  return gust_shown(sc, t_end)
             ? ", \\\n     NaN with boxes fillcolor rgb gust_colour fillstyle solid 1.0 noborder "
               "title 'gust'"
             : "";
}

double end_time(const std::vector<sim::RunResult>& runs, const sim::Scenario& sc) {
  double t = 0.0;
  for (const auto& r : runs)
    if (!r.trace.empty()) t = std::max(t, r.trace.back().t);
  return t > 0.0 ? t : sc.simulation.duration_s;
}

/// A case name as a figure prints it: "case2_saturation_no_awc" -> "Case 2: saturation no AWC"
/// (words split at '_'; a leading "caseN" becomes "Case N:"; "awc" is written "AWC").
std::string display_name(const std::string& name) {
  std::vector<std::string> words;
  std::string w;
  for (char c : name + "_") {
    if (c == '_') {
      if (!w.empty()) words.push_back(w);
      w.clear();
    } else {
      w += c;
    }
  }
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    std::string word = words[i];
    if (word == "awc") word = "AWC";
    if (i == 0 && word.size() > 4 && word.compare(0, 4, "case") == 0 &&
        std::all_of(word.begin() + 4, word.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      out = "Case " + word.substr(4) + (words.size() > 1 ? ":" : "");
      continue;
    }
    out += (out.empty() ? "" : " ") + word;
  }
  return out.empty() ? name : out;
}

/// A legend that takes `fw` x `fh` of the axes (fractions) goes to the corner of the data
/// range [x0, x1] x [y0, y1] with no data point under it; when every corner has data, the top
/// of the y range is raised so that the legend sits above the data. Returns the gnuplot corner
/// ("right top", ...) and the y range to set.
struct KeyPlace {
  std::string corner;
  double y0, y1;
};
KeyPlace place_key(const std::vector<std::array<double, 2>>& pts, double x0, double x1, double y0,
                   double y1, double fw, double fh) {
  if (!(y1 > y0)) {
    y0 -= 0.5;
    y1 += 0.5;
  }
  const char* const corners[4] = {"right top", "left top", "right bottom", "left bottom"};
  int best = -1;
  for (int c = 0; c < 4 && best < 0; ++c) {
    const bool right = c % 2 == 0, top = c < 2;
    const double xa = right ? x1 - fw * (x1 - x0) : x0, xb = right ? x1 : x0 + fw * (x1 - x0);
    const double ya = top ? y1 - fh * (y1 - y0) : y0, yb = top ? y1 : y0 + fh * (y1 - y0);
    bool empty = true;
    for (const auto& p : pts)
      if (p[0] >= xa && p[0] <= xb && p[1] >= ya && p[1] <= yb) {
        empty = false;
        break;
      }
    if (empty) best = c;
  }
  if (best >= 0) return {corners[best], y0, y1};
  // Above the data: the legend's share of the raised range is fh.
  return {"right top", y0, y0 + (y1 - y0) / (1.0 - std::min(fh, 0.6))};
}

/// The data range of some series over t0 <= t <= t1, padded by 6 % on each side.
std::array<double, 2> padded_range(const std::vector<std::array<double, 2>>& pts, double t0,
                                   double t1) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& p : pts)
    if (p[0] >= t0 && p[0] <= t1 && std::isfinite(p[1])) {
      lo = std::min(lo, p[1]);
      hi = std::max(hi, p[1]);
    }
  if (!(hi >= lo)) return {-1.0, 1.0};
  double pad = 0.06 * (hi - lo);
  if (!(pad > 0.0)) pad = std::max(1e-3, 0.05 * std::abs(hi));
  return {lo - pad, hi + pad};
}

/// The (t, value) points of the rows a series file keeps (what the figure draws).
void add_points(std::vector<std::array<double, 2>>& pts, const sim::RunResult& r, const Series& s,
                int buckets) {
  for (std::size_t k : m4_rows(r.trace, {s.member}, buckets))
    pts.push_back({r.trace[k].t, series_value(r, s, k)});
}

/// A round tick step (1, 2 or 5 times a power of ten) giving about n ticks over span.
double nice_step(double span, int n) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / n, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * mag;
}

// The 3D view's vertical axis is the height h = -z_W (up on the page is up in the world), but
// its tick labels read z_W itself, the coordinate of the scenario file and of the paper (z
// down): a tick at h carries the label -h. `h0`, `h1`: the axis range [m]; `step` its spacing.
std::string z_down_tics(double h0, double h1, double step) {
  AWQUAD_ASSERT(step > 0.0 && h1 >= h0, "z_down_tics: an empty axis");
  std::string t = "set ztics out nomirror (";
  const double first = std::ceil(h0 / step - 1e-9) * step;
  int n = 0;
  for (double h = first; h <= h1 + 1e-9 * step && n < 64; h = first + (++n) * step) {
    const double z = -h == 0.0 ? 0.0 : -h;  // no "-0"
    t += fmt::format("{}'{}' {}", n ? ", " : "", num(z), num(h));
  }
  return t + ")   # labels: z [m], down; positions: h = -z\n";
}

/// The legend's share of the axes for `rows` x `cols` entries of up to `chars` characters in
/// an axes box of w_in x h_in inches (7 pt text, spacing 1).
std::array<double, 2> key_fraction(int rows, int cols, int chars, double w_in, double h_in) {
  const double line_in = 8.4 / 72.0, char_in = 3.6 / 72.0, sample_in = 0.40;
  const double w = cols * (sample_in + (chars + 2) * char_in) + 0.08;
  const double h = rows * line_in + 0.10;
  return {std::min(1.0, w / w_in), std::min(0.9, h / h_in)};
}

// ---- Fig. 2 ---------------------------------------------------------------------------------

/// The axes of the top view [m] in W: the bounding box of the paths, start, goal and the
/// footprints of the obstacles in the view box (those near the paths), grown by a margin of
/// 4 % of its larger side (at least 0.15 m).
struct TopRange {
  double x0, x1, y0, y1, margin;
};
TopRange top_range(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs,
                   const std::vector<std::size_t>& with_trace, const Box3& vb) {
  double x0 = std::min(sc.start_W.x(), sc.goal_W.x()), x1 = std::max(sc.start_W.x(), sc.goal_W.x());
  double y0 = std::min(sc.start_W.y(), sc.goal_W.y()), y1 = std::max(sc.start_W.y(), sc.goal_W.y());
  auto add = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  };
  for (std::size_t i : with_trace)
    for (const auto& row : runs[i].trace) add(row.x, row.y);
  for (const auto& o : sc.obstacles)
    for (const auto& q : footprint(o, vb)) add(q[0], q[1]);
  const double margin = std::max(0.15, 0.04 * std::max(x1 - x0, y1 - y0));
  return {x0 - margin, x1 + margin, y0 - margin, y1 + margin, margin};
}

void fig2(std::vector<Job>& jobs, const sim::Scenario& sc, const std::vector<sim::RunResult>& runs) {
  const Box3 vb = view_box(sc, runs);
  const double diag = (vb.hi - vb.lo).norm();
  // Trajectories: one block per case (index i), columns t x y z h (altitude h = -z, up).
  std::string traj;
  std::vector<std::size_t> with_trace;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& t = runs[i].trace;
    if (t.empty()) continue;
    if (!with_trace.empty()) traj += "\n\n";
    traj += fmt::format("# index {}: case {} of the scenario (its name: case{} in the scripts)\n"
                        "# t x y z h [s, m]: h = -z is the altitude (W is z down)\n",
                        with_trace.size(), i + 1, with_trace.size());
    for (std::size_t k : path_rows(t, 1e-3 * diag))
      traj += fmt::format("{} {} {} {} {}\n", num(t[k].t), num(t[k].x), num(t[k].y), num(t[k].z),
                          num(-t[k].z));
    with_trace.push_back(i);
  }
  // Obstacles: wireframe polylines (blank-line separated), pm3d surfaces (index per grid),
  // footprints (index per obstacle).
  std::string wire = "# obstacle wireframes: x y z h (h = -z), one polyline per block\n";
  std::string surf = "# obstacle surfaces: x y z h (h = -z) grids for pm3d, one grid per index\n";
  std::string top_fp = "# obstacle footprints seen from above: x y, one polygon per index\n";
  int n_surf = 0, n_top = 0, n_wire = 0;
  for (const auto& o : sc.obstacles) {
    for (const auto& line : wireframe(o, vb)) {
      for (const Vec3& p : line)
        wire += fmt::format("{} {} {} {}\n", num(p.x()), num(p.y()), num(p.z()), num(-p.z()));
      wire += "\n";
      ++n_wire;
    }
    for (const auto& grid : surface_grids(o, vb)) {
      if (n_surf++) surf += "\n\n";
      for (const auto& row : grid) {
        for (const Vec3& p : row)
          surf += fmt::format("{} {} {} {}\n", num(p.x()), num(p.y()), num(p.z()), num(-p.z()));
        surf += "\n";
      }
    }
    const auto fp = footprint(o, vb);
    if (!fp.empty()) {
      if (n_top++) top_fp += "\n\n";
      for (const auto& p : fp) top_fp += fmt::format("{} {}\n", num(p[0]), num(p[1]));
    }
  }
  const std::string markers = fmt::format(
      "# index 0: start, index 1: goal (x y z h, h = -z)\n{} {} {} {}\n\n\n{} {} {} {}\n",
      num(sc.start_W.x()), num(sc.start_W.y()), num(sc.start_W.z()), num(-sc.start_W.z()),
      num(sc.goal_W.x()), num(sc.goal_W.y()), num(sc.goal_W.z()), num(-sc.goal_W.z()));
  // Where runs ended early: one index per kind of terminal event (collision, flip, ...), a
  // row per case that ended so (x y z h at its last row), drawn as a cross with a legend entry.
  std::vector<std::string> event_kinds;
  std::string events = "# terminal events: one index per kind, x y z h (h = -z) of each run's end\n";
  for (std::size_t i : with_trace) {
    const std::string e = terminal_event(runs[i]);
    if (!e.empty() && std::find(event_kinds.begin(), event_kinds.end(), e) == event_kinds.end())
      event_kinds.push_back(e);
  }
  for (std::size_t e = 0; e < event_kinds.size(); ++e) {
    events += fmt::format("{}# index {}: {}\n", e ? "\n\n" : "", e, event_kinds[e]);
    for (std::size_t i : with_trace)
      if (terminal_event(runs[i]) == event_kinds[e]) {
        const auto& b = runs[i].trace.back();
        events += fmt::format("{} {} {} {}   # case {}\n", num(b.x), num(b.y), num(b.z), num(-b.z), i + 1);
      }
  }
  auto event_plots = [&](bool three_d) {
    std::string p;
    for (std::size_t e = 0; e < event_kinds.size(); ++e)
      p += fmt::format(", \\\n     'fig2_events.dat' index {} using 2:1{} with points pt 2 ps 1.6 lw "
                       "1.5 lc rgb 'black' title {}",
                       e, three_d ? ":4" : "", gp_quote(event_kinds[e]));
    return p;
  };

  const std::string ranges = fmt::format(
      "# The view box [m] in W. The plot axes are (y, x, altitude h = -z): with z down, (y, x, h)\n"
      "# is right-handed, so the picture is not mirrored (x points up the page seen from above).\n"
      "x0 = {}; x1 = {}; y0 = {}; y1 = {}; alt0 = {}; alt1 = {}\n",
      num(vb.lo.x()), num(vb.hi.x()), num(vb.lo.y()), num(vb.hi.y()), num(-vb.hi.z()),
      num(-vb.lo.z()));
  // Cases whose path lies on an earlier one's (within a line width) say so in the legend, and
  // the later one is drawn dashed over it (every case has its own dash pattern).
  std::vector<std::string> case_titles;
  std::string colours = "# The line styles of the cases (11, 12, ...): colour and dash pattern\n";
  for (std::size_t j = 0; j < with_trace.size(); ++j) {
    const auto& tj = runs[with_trace[j]].trace;
    std::string title = display_name(runs[with_trace[j]].case_spec.name);
    for (std::size_t e = 0; e < j; ++e) {
      const auto& te = runs[with_trace[e]].trace;
      if (te.size() != tj.size()) continue;
      double dmax = 0.0;
      for (std::size_t k = 0; k < tj.size(); ++k)
        dmax = std::max(dmax, (Vec3(tj[k].x, tj[k].y, tj[k].z) - Vec3(te[k].x, te[k].y, te[k].z)).norm());
      if (!(dmax <= 2e-3 * diag)) continue;
      const std::string other = display_name(runs[with_trace[e]].case_spec.name);
      const std::string short_other = other.substr(0, other.find(':'));
      title += dmax == 0.0 ? " (identical to " + short_other + ")"
                           : fmt::format(" (within {:.0f} mm of {})", std::ceil(1e3 * dmax), short_other);
      break;
    }
    case_titles.push_back(title);
    colours += fmt::format("set style line {} lw 1.2 lc rgb '{}' dt {}   # case {}\n", 11 + j,
                           case_colour(with_trace[j]), case_dash(with_trace[j]), with_trace[j] + 1);
  }
  std::vector<std::pair<std::string, std::string>> names;
  for (std::size_t j = 0; j < with_trace.size(); ++j)
    names.emplace_back(fmt::format("case{}", j), case_titles[j]);

  auto traj_plots = [&](bool three_d) {
    std::string p;
    for (std::size_t j = 0; j < with_trace.size(); ++j)
      p += fmt::format(", \\\n     'fig2_trajectories.dat' index {} using 3:2{} with lines ls {} "
                       "title case{} noenhanced",
                       j, three_d ? ":5" : "", 11 + j, j);
    return p;
  };
  // Start and goal are labelled beside their markers (not in the legend).
  auto marker_labels = [&](bool three_d) {
    std::string l;
    const Vec3* pts3[2] = {&sc.start_W, &sc.goal_W};
    const char* what[2] = {"start", "goal"};
    for (int m = 0; m < 2; ++m)
      l += fmt::format("set label {} '{}' at first {}, {}{} offset 0.7, 0 front\n", m + 1, what[m],
                       num(pts3[m]->y()), num(pts3[m]->x()),
                       three_d ? ", " + num(-pts3[m]->z()) : std::string());
    return l;
  };
  const double sx = vb.hi.y() - vb.lo.y(), sy = vb.hi.x() - vb.lo.x(), sz = vb.hi.z() - vb.lo.z();
  auto step = [](double span) { return nice_step(span, 5); };

  {  // 3D
    Job j;
    j.info = {"fig2_trajectories_3d", "Trajectories in 3D",
              "Fig. 2: the trajectories of all cases in 3D with the obstacles (solids with a "
              "wireframe, all drawn alike), start (circle) and goal (star); a cross marks where a "
              "run ended early (collision, flip, ...). The vertical axis points up; its ticks read z, "
              "the world frame's z-down coordinate (so z falls as the vehicle climbs); the "
              "horizontal axes are y and x, which with up on the page is the world unmirrored. Paths are drawn over the solids."};
    j.size = {3.5, 3.1};
    j.names = names;
    j.setup = ranges + colours +
              "set xrange [y0:y1]   # the horizontal plot axes are W y, then W x\n"
              "set yrange [x0:x1]\n"
              "set zrange [alt0:alt1]\n"
              "set xyplane at alt0\n"
              "set view 62, 32, 1.3 # rotation about x, then z [deg], and zoom: turn the view here\n"
              "set view equal xyz   # equal scales on the three axes\n"
              "unset mxtics; unset mytics; unset mztics\n"
              "set key at screen 0.01, screen 0.99 left top reverse Left box opaque\n"
              "# The plot fills the canvas less a margin on each side, so that no label is cut\n"
              "set lmargin 0; set rmargin 0; set tmargin 0; set bmargin 0\n"
              "set origin 0.09, -0.05; set size 0.85, 1.02\n"
              "# The solids: opaque, one shade, hidden surfaces removed (pm3d depthorder), so\n"
              "# that overlapping obstacles look alike\n"
              "obstacle_colour = '#d3d7dc'\n"
              "set style fill solid 1.0 noborder\n"
              "set pm3d depthorder\nunset colorbox\n";
    // Two layers with one view: the axes and the solids, then the wireframes, paths and markers
    // over them (gnuplot draws depth-sorted pm3d after the lines of the same plot).
    const std::string axes = fmt::format(
        "set border 31 lw 0.5   # the floor box and the vertical axis\n"
        "set xtics {} offset 0, -0.2 out nomirror; set ytics {} offset 0.3, -0.2 out nomirror\n"
        "{}"
        "set grid x y z vertical lw 0.35 lc rgb '#dcdcdc'\n"
        "# Axis labels beside their tick labels, inside the canvas\n"
        "set xlabel 'y [m]' offset 0, -0.4\nset ylabel 'x [m]' offset 0.5, -0.5\n"
        "set zlabel 'z [m] (down)' rotate parallel offset -0.6, 0\n",
        num(step(sx)), num(step(sy)), z_down_tics(-vb.hi.z(), -vb.lo.z(), step(sz)));
    std::string p = "set multiplot\n# Layer 1: the axes, the shadows of the paths on the floor, the solids\n" +
                    axes + "unset label\nunset key\nsplot NaN notitle";
    if (n_surf)
      p += ", \\\n     'fig2_obstacles_surface.dat' using 2:1:4 with pm3d fillcolor rgb "
           "obstacle_colour notitle";
    for (std::size_t k = 0; k < with_trace.size(); ++k)
      p += fmt::format(", \\\n     'fig2_trajectories.dat' index {} using 3:2:(alt0) with lines "
                       "lw 0.6 dt 1 lc rgb '#c8c8c8' notitle",
                       k);
    p += "\n# Layer 2: the same view without axes: wireframes, paths, markers, legend\n"
         "unset border; unset xtics; unset ytics; unset ztics; unset grid\n"
         "unset xlabel; unset ylabel; unset zlabel\nset key\n" +
         marker_labels(true) + "splot NaN notitle";
    if (n_wire)
      p += ", \\\n     'fig2_obstacles_wire.dat' using 2:1:4 with lines lw 0.3 dt 1 lc rgb "
           "'#6b7078' notitle";
    p += traj_plots(true);
    p += event_plots(true);
    p += ", \\\n     'fig2_markers.dat' index 0 using 2:1:4 with points pt 7 ps 0.7 lc rgb "
         "'black' notitle";
    p += ", \\\n     'fig2_markers.dat' index 1 using 2:1:4 with points pt 3 ps 1.1 lw 1 lc "
         "rgb 'black' notitle\n";
    p += "unset multiplot\n";
    j.plot = p;
    j.data = {{"fig2_trajectories.dat", traj}, {"fig2_markers.dat", markers}};
    if (!event_kinds.empty()) j.data.emplace_back("fig2_events.dat", events);
    if (n_wire) j.data.emplace_back("fig2_obstacles_wire.dat", wire);
    if (n_surf) j.data.emplace_back("fig2_obstacles_surface.dat", surf);
    jobs.push_back(std::move(j));
  }
  {  // Top view
    Job j;
    j.info = {"fig2_trajectories_top", "Trajectories seen from above",
              "Fig. 2, top view: the trajectories seen from above (x up the page, y to the right, "
              "as the z-down world looks from above), obstacle footprints shaded, start (circle) and goal "
              "(star); a cross marks where a run ended early. The axes fit the paths and the "
              "obstacles near them, at equal scales."};
    j.names = names;
    // The axes fit what is drawn (paths, start, goal, the footprints of the obstacles near the
    // paths, clipped to the view box) with a small margin; the legend is below the axes.
    const TopRange tr = top_range(sc, runs, with_trace, vb);
    const double tx = tr.y1 - tr.y0, ty = tr.x1 - tr.x0;
    // The axes box: 3.5 in wide less the margins, its height from the equal scales; when that
    // would be too tall, the box narrows instead (the width stays one column).
    const double left = 0.50, right = 0.10, top = 0.07, bottom = 0.38;
    const int key_entries = static_cast<int>(with_trace.size() + event_kinds.size()) + (n_top ? 1 : 0);
    const double key_h = 0.105 * key_entries + 0.08;  // one entry a line
    double box_w = 3.5 - left - right, box_h = box_w * ty / tx;
    const double max_box_h = 4.2;
    if (box_h > max_box_h) {
      box_w *= max_box_h / box_h;
      box_h = max_box_h;
    }
    j.size = {3.5, top + box_h + bottom + key_h};
    const double box_left = left + 0.5 * (3.5 - left - right - box_w);  // centred when narrowed
    j.setup = ranges + colours +
              fmt::format("# The axes: the paths and the obstacles near them, a margin of {} m\n"
                          "x0 = {}; x1 = {}; y0 = {}; y1 = {}\n",
                          num(tr.margin), num(tr.x0), num(tr.x1), num(tr.y0), num(tr.y1)) +
              "set xrange [y0:y1]   # seen from above (z down): y to the right, x up the page\n"
              "set yrange [x0:x1]\n"
              "set size ratio -1    # equal scales\n"
              "set xlabel 'y [m]'\nset ylabel 'x [m]'\n" +
              fmt::format("key_h = {}   # the legend's height below the axes [in]\n", num(key_h)) +
              "set key at screen 0.5, screen 0.02/height_in center bottom vertical reverse Left\n" +
              marker_labels(false) +
              fmt::format("set lmargin at screen {}/width_in; set rmargin at screen {}/width_in\n",
                          num(box_left), num(box_left + box_w)) +
              fmt::format("set bmargin at screen ({} + key_h)/height_in; set tmargin at screen 1 - "
                          "{}/height_in\n",
                          num(bottom), num(top));
    std::string p = "plot ";
    if (n_top)
      p += fmt::format("for [i=0:{}] 'fig2_obstacles_top.dat' index i using 2:1 with filledcurves "
                       "closed fillcolor rgb '#b9bec5' fillstyle solid 0.6 border lc rgb '#6b7078' "
                       "lw 0.5 dt 1 title (i == 0 ? 'obstacle' : '')",
                       n_top - 1);
    else
      p += "NaN notitle";
    p += traj_plots(false);
    p += event_plots(false);
    p += ", \\\n     'fig2_markers.dat' index 0 using 2:1 with points pt 7 ps 0.7 lc rgb 'black' "
         "notitle";
    p += ", \\\n     'fig2_markers.dat' index 1 using 2:1 with points pt 3 ps 1.1 lw 1 lc rgb "
         "'black' notitle\n";
    j.plot = p;
    j.data = {{"fig2_trajectories.dat", traj}, {"fig2_markers.dat", markers}};
    if (!event_kinds.empty()) j.data.emplace_back("fig2_events.dat", events);
    if (n_top) j.data.emplace_back("fig2_obstacles_top.dat", top_fp);
    jobs.push_back(std::move(j));
  }
}

double activity_end(const std::vector<sim::RunResult>& runs, const sim::Scenario& sc);

// ---- Figs. 3-5: rotor speeds ------------------------------------------------------------------

void rotors(std::vector<Job>& jobs, const sim::Scenario& sc, const std::vector<sim::RunResult>& runs,
            const ReportOptions& opt) {
  const bool paper_like = runs.size() <= 3;
  const double t_end = end_time(runs, sc);
  std::set<std::string> stems;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& r = runs[i];
    if (r.trace.empty()) continue;
    const std::string slug = file_slug(r.case_spec.name);
    std::string stem =
        i < 3 ? fmt::format("fig{}_rotors_{}", 3 + i, slug) : fmt::format("rotors_{}", slug);
    for (int k = 2; !stems.insert(stem).second; ++k)  // two names with one slug
      stem = fmt::format("rotors_{}_{}", slug, k);
    const bool sat = r.case_spec.saturation;
    using R = sim::TraceRow;
    const std::vector<Series> series = {
        {"w1", &R::w1, true},         {"w2", &R::w2, true},         {"w3", &R::w3, true},
        {"w4", &R::w4, true},         {"w1_cmd", &R::w1_cmd, true}, {"w2_cmd", &R::w2_cmd, true},
        {"w3_cmd", &R::w3_cmd, true}, {"w4_cmd", &R::w4_cmd, true}};
    std::string data = series_file(r, series, opt.buckets,
                                   fmt::format("rotor speeds [rad/s] of case {}", i + 1));
    // The terminal event (collision, flip, ...): the curves end there and a cross marks it.
    const std::string event = terminal_event(r);
    const double t_event = r.trace.back().t;
    if (!event.empty()) {
      data += fmt::format("\n\n# index 8: the terminal event ({}) at t = {} s: t and the applied "
                          "speed of each rotor there, one row per rotor\n",
                          event, num(t_event));
      for (int k = 0; k < 4; ++k)
        data += fmt::format("{} {}\n", num(t_event),
                            num(series_value(r, series[static_cast<std::size_t>(k)], r.trace.size() - 1)));
    }
    Job j;
    j.info.stem = stem;
    j.info.title = "Rotor speeds, " + display_name(r.case_spec.name);
    j.info.caption = fmt::format(
        "{}Rotor speeds of {} (saturation {}, AWC {}): applied ω1..ω4{}, and the limit "
        "ω_max = {} rad/s (thin black). {}Speeds are signed roots sign(s)·√|s| of the squared "
        "speeds s = ω² of eq. (54), so a negative value is a negative ω² ({}). The gust window "
        "is shaded.",
        i < 3 && paper_like ? fmt::format("Fig. {}: ", 3 + i) : "", r.case_spec.name,
        sat ? "on" : "off", r.case_spec.awc ? "on" : "off",
        sat ? " (solid, dashed, dash-dot, dash-dot-dot) and commanded (thin dotted, before "
              "clipping)"
            : " (commanded = applied: this case does not clip)",
        num(sc.vehicle.rotor_speed_max),
        event.empty() ? ""
                      : fmt::format("The run ends in a {} at t = {} s (×): the curves end there. ",
                                    event, num(t_event)),
        sat ? "commanded only: the rotors apply 0" : "this case applies it");
    const double t_zoom = activity_end(runs, sc);
    const bool zoom = t_zoom < t_end;
    // The legend sits above the axes, outside them: the y ranges are those of the data.
    const int entries = 4 + (sat ? 1 : 0) + 1 + (gust_shown(sc, t_end) ? 1 : 0) + (event.empty() ? 0 : 1);
    // Three columns fit one column's width at 7 pt; a row is 0.125 in.
    const int key_cols = std::min(3, entries), key_rows = (entries + key_cols - 1) / key_cols;
    const double key_h = 0.125 * key_rows + 0.08, top = 0.06 + key_h, bottom = 0.36, gap = 0.46,
                 panel_h = 1.1;
    j.size = {3.5, top + bottom + (zoom ? 2.0 * panel_h + gap : 1.6 * panel_h)};
    const double wmax = sc.vehicle.rotor_speed_max;
    std::vector<std::array<double, 2>> pts;
    for (std::size_t s2 = 0; s2 < series.size(); ++s2)
      if (sat || s2 < 4) add_points(pts, r, series[s2], opt.buckets);
    for (int k = 0; k <= 20; ++k) pts.push_back({t_end * k / 20.0, wmax});
    const auto yr_all = padded_range(pts, 0.0, t_end);
    const auto yr_zoom = padded_range(pts, 0.0, zoom ? t_zoom : t_end);
    std::string setup = fmt::format("wmax = {}   # rotor_speed_max [rad/s]\n", num(wmax));
    for (int k = 0; k < 4; ++k) setup += fmt::format("colour{} = '{}'\n", k + 1, kRotorColours[k]);
    setup += gust_object(sc, t_end);
    setup += fmt::format("t_end = {}   # the time axis of the whole run [s]\n", num(t_end));
    if (!event.empty())
      setup += fmt::format("t_event = {}   # this case's run ends here: {}\n", num(t_event), event);
    if (zoom)
      setup += fmt::format("t_zoom = {}   # panel (b) shows 0 <= t <= t_zoom [s]\n", num(t_zoom));
    setup += fmt::format(
        "w_lo = {}; w_hi = {}   # the rotor speed axis [rad/s]: the data's range, padded\n",
        num(yr_all[0]), num(yr_all[1]));
    if (zoom)
      setup += fmt::format("w_lo_zoom = {}; w_hi_zoom = {}   # that of panel (b)\n",
                           num(yr_zoom[0]), num(yr_zoom[1]));
    setup += "set ylabel 'rotor speed [rad/s]'\n"
             "# Panel labels (a), (b): opaque, over the data in the top left corner\n"
             "set style textbox opaque noborder margins 1, 1\n";
    j.setup = setup;
    const std::string file = stem + ".dat";
    auto plot = [&](bool with_key) {
      std::string p = "plot ";
      bool first = true;
      auto sep = [&] {
        const char* s2 = first ? "" : ", \\\n     ";
        first = false;
        return s2;
      };
      if (sat)
        for (int k = 1; k <= 4; ++k)
          p += fmt::format("{}'{}' index {} using 1:2 with lines lw 0.5 dt {} lc rgb colour{} notitle",
                           sep(), file, 3 + k, plot::kDottedPattern, k);
      for (int k = 1; k <= 4; ++k)
        p += fmt::format("{}'{}' index {} using 1:2 with lines lt {} lc rgb colour{} title {}", sep(),
                         file, k - 1, k, k, with_key ? fmt::format("'ω_{}'", k) : "''");
      if (sat && with_key)
        p += fmt::format(", \\\n     NaN with lines lw 0.5 dt {} lc rgb 'black' title 'commanded'",
                         plot::kDottedPattern);
      p += fmt::format(", \\\n     wmax with lines ls 9 title {}", with_key ? "'ω_{max}'" : "''");
      if (with_key) p += gust_key(sc, t_end);
      if (!event.empty())
        p += fmt::format(", \\\n     '{}' index 8 using 1:2 with points pt 2 ps 1.3 lw 1.5 lc rgb "
                         "'black' title {}",
                         file, with_key ? gp_quote(event) : "''");
      return p + "\n";
    };
    const std::string key = fmt::format(
        "set key at screen 0.5, screen 1 - 0.03/height_in center top horizontal maxcols {} "
        "maxrows {} width 1 Left reverse\n",
        key_cols, key_rows);
    std::string p;
    if (zoom) {
      p += fmt::format(
          "set multiplot layout 2,1 margins 0.47/width_in, 1 - 0.08/width_in, {}/height_in, "
          "1 - {}/height_in spacing 0, {}/height_in\n",
          num(bottom), num(top), num(gap));
      p += "# Panel (a): the whole run\n"
           "set xrange [0:t_end]\nset xlabel 't [s]' offset 0, 0.4\nset yrange [w_lo:w_hi]\n" +
           fmt::format("set ytics {}\n", num(nice_step(yr_all[1] - yr_all[0], 4))) + key +
           "set label 20 '(a)' at graph 0.015, graph 0.88 left front boxed\n" + plot(true);
      p += "# Panel (b): the start, where the rotors clip\n"
           "unset key\nset xrange [0:t_zoom]\nset xlabel 't [s]' offset 0, 0.4\n"
           "set yrange [w_lo_zoom:w_hi_zoom]\n" +
           fmt::format("set ytics {}\n", num(nice_step(yr_zoom[1] - yr_zoom[0], 4))) +
           "set label 20 '(b)' at graph 0.015, graph 0.88 left front boxed\n" + plot(false);
      p += "unset multiplot\n";
    } else {
      p += fmt::format(
          "set lmargin at screen 0.47/width_in; set rmargin at screen 1 - 0.08/width_in\n"
          "set bmargin at screen {}/height_in; set tmargin at screen 1 - {}/height_in\n",
          num(bottom), num(top));
      p += "set xrange [0:t_end]\nset xlabel 't [s]'\nset yrange [w_lo:w_hi]\n" + key + plot(true);
    }
    j.plot = p;
    j.data = {{file, data}};
    jobs.push_back(std::move(j));
  }
}

// ---- Figs. 6-7: velocities and Euler angles of the focus case --------------------------------

void tracking(std::vector<Job>& jobs, const sim::Scenario& sc,
              const std::vector<sim::RunResult>& runs, const ReportOptions& opt) {
  const int fi = focus_case(runs);
  if (fi < 0 || runs[fi].trace.empty()) return;
  const auto& r = runs[fi];
  const double t_end = end_time(runs, sc);
  const bool paper_like = runs.size() <= 3;
  struct Panel {
    const char* actual;
    const char* desired;
    const char* label;    ///< the axis label (enhanced text)
    const char* a_title;  ///< legend entries (enhanced text)
    const char* d_title;
  };
  auto make = [&](const std::string& stem, const std::string& title, const std::string& caption,
                  const std::string& unit, std::vector<Panel> panels,
                  std::vector<Series> series) {
    Job j;
    j.info = {stem, title, caption};
    const double panel_gap = 0.08, top = 0.06, bottom = 0.36, left = 0.50, right = 0.08;
    j.size = {3.5, 3.6};
    const double box_h = (j.size.height_in - top - bottom - panel_gap * static_cast<double>(panels.size() - 1)) /
                         static_cast<double>(panels.size());
    const double box_w = j.size.width_in - left - right;
    std::string setup = gust_object(sc, t_end);
    setup += fmt::format("t0 = 0; t1 = {}   # the time axis [s]: narrow it to zoom in\n"
                         "set xrange [t0:t1]\n",
                         num(t_end));
    setup += "colour_actual = '" + std::string(case_colour(static_cast<std::size_t>(fi))) +
             "'; colour_desired = 'black'\n";
    j.setup = setup;
    const std::string file = stem + ".dat";
    std::string p = fmt::format(
        "# {} panels, one time axis: the same left and right margins for each (aligned)\n"
        "set multiplot layout {},1 margins {}/width_in, 1 - {}/width_in, {}/height_in, "
        "1 - {}/height_in spacing 0, {}/height_in\n",
        panels.size(), panels.size(), left, right, bottom, top, panel_gap);
    for (std::size_t k = 0; k < panels.size(); ++k) {
      const auto& pn = panels[k];
      auto index_of = [&](const char* name) {
        for (std::size_t i = 0; i < series.size(); ++i)
          if (series[i].name == name) return i;
        return series.size();
      };
      const std::size_t ia = index_of(pn.actual), id = index_of(pn.desired);
      std::vector<std::array<double, 2>> pts;
      add_points(pts, r, series[ia], opt.buckets);
      add_points(pts, r, series[id], opt.buckets);
      // Small signals are shown in milli-units, so the tick labels stay short.
      double peak = 0.0;
      for (const auto& q : pts)
        if (std::isfinite(q[1])) peak = std::max(peak, std::abs(q[1]));
      const double scale = peak > 0.0 && peak < 0.02 ? 1e3 : 1.0;
      for (auto& q : pts) q[1] *= scale;
      const auto yr = padded_range(pts, 0.0, t_end);
      const bool gust = k == 0 && gust_shown(sc, t_end);
      const auto kf = key_fraction(1, gust ? 3 : 2, 4, box_w, box_h);
      const KeyPlace kp = place_key(pts, 0.0, t_end, yr[0], yr[1], kf[0], kf[1]);
      p += fmt::format("# Panel {}: {}\n", k + 1, pn.actual);
      p += fmt::format("set ylabel '{} [{}{}]'\nset yrange [{}:{}]\nset ytics {}\n", pn.label,
                       scale == 1.0 ? "" : "m", unit, num(kp.y0), num(kp.y1), num(nice_step(yr[1] - yr[0], 4)));
      p += fmt::format("scale = {}   # the values are plotted times this (1000: milli-units)\n", num(scale));
      p += "set key inside " + kp.corner + " horizontal width 1\n";
      p += k + 1 == panels.size() ? "set xlabel 't [s]'\nset format x '% h'\n"
                                  : "unset xlabel\nset format x ''\n";
      p += fmt::format(
          "plot '{}' index {} using 1:($2*scale) with lines lw 1.0 dt 1 lc rgb colour_actual title '{}', \\\n"
          "     '{}' index {} using 1:($2*scale) with lines lw 0.8 dt (7,4) lc rgb colour_desired title '{}'{}\n",
          file, ia, pn.a_title, file, id, pn.d_title, gust ? gust_key(sc, t_end) : "");
    }
    p += "unset multiplot\n";
    j.plot = p;
    j.data = {{file, series_file(r, series, opt.buckets,
                                 fmt::format("{} of case {}", stem, fi + 1))}};
    jobs.push_back(std::move(j));
  };
  using R = sim::TraceRow;
  const std::string who = display_name(r.case_spec.name);
  make("fig6_velocities", "Velocities vs desired, " + who,
       fmt::format("{}Translational velocities (u, v, w) = (vx, vy, vz) in W of {} (solid) against "
                   "the desired (u_d, v_d, w_d) from the reference filters (dashed). w is positive "
                   "down. The gust window is shaded.",
                   paper_like ? "Fig. 6: " : "", r.case_spec.name),
       "m/s",
       {{"vx", "u_d", "u", "u", "u_d"}, {"vy", "v_d", "v", "v", "v_d"}, {"vz", "w_d", "w", "w", "w_d"}},
       {{"vx", &R::vx}, {"vy", &R::vy}, {"vz", &R::vz}, {"u_d", &R::u_d, true},
        {"v_d", &R::v_d, true}, {"w_d", &R::w_d, true}});
  make("fig7_euler", "Euler angles vs desired, " + who,
       fmt::format("{}Euler angles (φ, θ, ψ) of {} (solid) against the commanded (φ_d, θ_d, ψ_d) "
                   "of eq. (52) (dashed). The gust window is shaded.",
                   paper_like ? "Fig. 7: " : "", r.case_spec.name),
       "rad",
       {{"phi", "phi_d", "φ", "φ", "φ_d"}, {"theta", "theta_d", "θ", "θ", "θ_d"},
        {"psi", "psi_d", "ψ", "ψ", "ψ_d"}},
       {{"phi", &R::phi}, {"theta", &R::theta}, {"psi", &R::psi}, {"phi_d", &R::phi_d, true},
        {"theta_d", &R::theta_d, true}, {"psi_d", &R::psi_d, true}});
}

// ---- Timelines --------------------------------------------------------------------------------

double last_dt(const sim::Trace& t) {
  return t.size() >= 2 ? t[t.size() - 1].t - t[t.size() - 2].t : 0.0;
}

struct Lane {
  std::string label;
  std::vector<Interval> iv;
};
struct Panel {
  std::string title;
  std::vector<Lane> lanes;
};
struct State {
  int id;
  std::string label;
  std::string colour;
  double half_height;  ///< of the bar, in lane units
};

std::string state_var(int id) { return id < 0 ? fmt::format("colour_m{}", -id) : fmt::format("colour_{}", id); }

/// A timeline figure: one panel per case, one lane per signal, a bar per interval coloured by
/// its state. The time axis ends at t_hi (the end of the activity, see activity_end()).
Job timeline_job(const std::string& stem, const std::string& title, const std::string& caption,
                 const std::vector<Panel>& panels, const std::vector<State>& states,
                 const sim::Scenario& sc, double t_hi, double t_end) {
  Job j;
  j.info = {stem, title, caption};
  std::string data = "# lane t_start t_end state: one block per panel (gnuplot index i)\n# states:";
  for (const auto& st : states) data += fmt::format(" {} = {};", st.id, io::gnuplot_comment(st.label));
  data += "\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    if (p) data += "\n\n";
    data += fmt::format("# index {}: panel {}; lanes", p, p + 1);
    for (std::size_t l = 0; l < panels[p].lanes.size(); ++l)
      data += fmt::format(" {} = {}", l + 1, io::gnuplot_comment(panels[p].lanes[l].label));
    data += "\n";
    bool any = false;
    for (std::size_t l = 0; l < panels[p].lanes.size(); ++l)
      for (const auto& iv : panels[p].lanes[l].iv) {
        data += fmt::format("{} {} {} {}\n", l + 1, num(iv.t0), num(iv.t1), iv.state);
        any = true;
      }
    if (!any) data += "0 NaN NaN 0\n";  // keeps the block
  }
  // gap: the tick labels of a panel plus the title of the next one [in].
  const double key_h = 0.36, top = 0.04, bottom = 0.36, gap = 0.42, panel_h = 0.62;
  j.size = {3.5, top + key_h + bottom + static_cast<double>(panels.size()) * panel_h +
                     static_cast<double>(panels.size() - 1) * gap};
  for (std::size_t p = 0; p < panels.size(); ++p)
    j.names.emplace_back(fmt::format("panel{}", p + 1), display_name(panels[p].title));
  std::string setup = gust_object(sc, t_end);
  setup += fmt::format(
      "t0 = 0; t1 = {}   # the time axis [s] (the run ends at {} s; nothing is clipped after {})\n",
      num(t_hi), num(t_end), num(t_hi));
  setup += "set xrange [t0:t1]\n"
           "set grid noytics\nset style fill solid 1.0 noborder\n"
           "unset mytics\nset ytics scale 0\n"
           "# The legend above the first panel, clear of the data.\n"
           + fmt::format("set key at screen 0.5, screen 1 - 0.03/height_in center top horizontal "
                         "maxcols {} maxrows 2 width 1\n",
                         (states.size() + (gust_shown(sc, t_end) ? 1 : 0) + 1) / 2);
  for (const auto& st : states)
    setup += fmt::format("{} = '{}'   # state {}: {}\n", state_var(st.id), st.colour, st.id,
                         io::gnuplot_comment(st.label));
  j.setup = setup;
  std::string p = fmt::format(
      "# One panel per case, one time axis: the same left and right margins for each (aligned)\n"
      "set multiplot layout {},1 margins 0.42/width_in, 1 - 0.08/width_in, {}/height_in, "
      "1 - {}/height_in spacing 0, {}/height_in\n",
      panels.size(), num(bottom), num(top + key_h + 0.14), num(gap));
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const auto& lanes = panels[k].lanes;
    std::string tics;
    for (std::size_t l = 0; l < lanes.size(); ++l)
      tics += fmt::format("{}{} {}", l ? ", " : "", gp_quote(lanes[l].label), l + 1);
    std::set<int> present;
    for (const auto& lane : lanes)
      for (const auto& iv : lane.iv) present.insert(iv.state);
    p += fmt::format("set yrange [0.4:{}.6]\nset ytics ({})\n", lanes.size(), tics);
    p += fmt::format("set title panel{}{} noenhanced offset 0, -0.7 font ',7'\n", k + 1,
                     present.empty() ? ".': none'" : "");
    p += k + 1 == panels.size() ? "set xlabel 't [s]'\nset format x '% h'\n"
                                : "unset xlabel\nset format x '% h'\n";
    p += "plot NaN notitle";
    for (const auto& st : states) {
      if (k == 0)  // the key, once: a filled sample per state
        p += fmt::format(", \\\n     NaN with boxes fillcolor rgb {} title {}", state_var(st.id),
                         gp_quote(st.label));
      if (present.count(st.id))
        p += fmt::format(
            ", \\\n     '{}.dat' index {} using (($2+$3)/2):($4 == {} ? $1 : NaN):(($3-$2)/2):({}) "
            "with boxxyerror fillcolor rgb {} notitle",
            stem, k, st.id, st.half_height, state_var(st.id));
    }
    if (k == 0) p += gust_key(sc, t_end);
    if (k == 0) p += "\nunset key";
    p += "\n";
  }
  p += "unset multiplot\n";
  j.plot = p;
  j.data = {{stem + ".dat", data}};
  return j;
}

/// Per-row rotor clipping state of a trace: +1 above w_max, -1 a negative w^2, 0 none.
std::vector<int> rotor_state(const sim::Trace& t, int m, double wmax) {
  const Member cmd[4] = {&sim::TraceRow::w1_cmd, &sim::TraceRow::w2_cmd, &sim::TraceRow::w3_cmd,
                         &sim::TraceRow::w4_cmd};
  std::vector<int> st(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double w = t[k].*cmd[m];
    st[k] = w > wmax ? 1 : (w < 0.0 ? -1 : 0);
  }
  return st;
}

std::vector<double> times_of(const sim::Trace& t) {
  std::vector<double> v(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) v[k] = t[k].t;
  return v;
}

/// Where the interesting part of the time axis ends: after the last rotor clipping of any case
/// and the gust, with a margin, rounded up; the run's end when that is most of the run.
double activity_end(const std::vector<sim::RunResult>& runs, const sim::Scenario& sc) {
  const double t_end = end_time(runs, sc);
  double last = sc.wind.enabled && sc.wind.magnitude_N > 0.0 ? sc.wind.t_end_s : 0.0;
  for (const auto& r : runs)
    for (int m = 0; m < 4; ++m)
      for (const auto& iv : intervals(times_of(r.trace), rotor_state(r.trace, m, sc.vehicle.rotor_speed_max),
                                      last_dt(r.trace)))
        last = std::max(last, iv.t1);
  double hi = 1.25 * last + 0.5;
  hi = hi > 2.0 ? std::ceil(hi) : std::ceil(2.0 * hi) / 2.0;
  return hi >= 0.7 * t_end ? t_end : hi;
}

void saturation_timeline(std::vector<Job>& jobs, const sim::Scenario& sc,
                         const std::vector<sim::RunResult>& runs) {
  std::vector<Panel> panels;
  for (const auto& r : runs) {
    if (!r.case_spec.saturation || r.trace.empty()) continue;
    Panel pn{r.case_spec.name, {}};
    for (int m = 0; m < 4; ++m)
      pn.lanes.push_back({fmt::format("ω_{}", m + 1),
                          intervals(times_of(r.trace), rotor_state(r.trace, m, sc.vehicle.rotor_speed_max),
                                    last_dt(r.trace))});
    panels.push_back(std::move(pn));
  }
  if (panels.empty()) return;
  jobs.push_back(timeline_job(
      "saturation_timeline", "Rotor saturation timelines",
      fmt::format("When each rotor command is clipped, per case with saturation: above ω_max = {} "
                  "rad/s (red) or below 0, a negative ω² commanded (blue), from the commanded "
                  "speeds w*_cmd of every recorded control step. The gust window is shaded.",
                  num(sc.vehicle.rotor_speed_max)),
      panels, {{1, "ω_{cmd} > ω_{max}", "#c0392b", 0.32}, {-1, "ω^2_{cmd} < 0", "#0b3c8c", 0.32}}, sc,
      activity_end(runs, sc), end_time(runs, sc)));
}

/// The Remark 1/2 regime timeline, when the trace has the regime columns (docs/trace.md).
void regime_timeline(std::vector<Job>& jobs, const sim::Scenario& sc,
                     const std::vector<sim::RunResult>& runs) {
  const char* const chan[4] = {"T", "tau1", "tau2", "tau3"};
  const char* const label[4] = {"T", "τ_1", "τ_2", "τ_3"};
  std::optional<Member> reg[4], ok[4];
  for (int c = 0; c < 4; ++c) {
    reg[c] = column(std::string("sector_") + chan[c]);
    ok[c] = column(std::string("online_ok_") + chan[c]);
    if (!reg[c] || !ok[c]) return;  // an older trace schema
  }
  std::vector<Panel> panels;
  for (const auto& r : runs) {
    if (!r.case_spec.saturation || r.trace.empty()) continue;
    const auto& t = r.trace;
    const auto times = times_of(t);
    Panel pn{r.case_spec.name, {}};
    for (int c = 0; c < 4; ++c) {
      std::vector<int> regime(t.size()), fail(t.size());
      for (std::size_t k = 0; k < t.size(); ++k) {
        const double g = t[k].*(*reg[c]);
        regime[k] = g > 1.5 ? 2 : (g > 0.5 ? 1 : 0);
        fail[k] = t[k].*(*ok[c]) < 0.5 ? 3 : 0;
      }
      Lane lane{label[c], intervals(times, regime, last_dt(t))};
      for (const auto& iv : intervals(times, fail, last_dt(t))) lane.iv.push_back(iv);
      pn.lanes.push_back(std::move(lane));
    }
    panels.push_back(std::move(pn));
  }
  if (panels.empty()) return;
  jobs.push_back(timeline_job(
      "regime_timeline", "Saturation regimes per channel (Section III-A, Remarks 1-2)",
      "Per channel (T, τ1..τ3) and case with saturation: saturated with the sector condition "
      "(16)/(34) holding (orange), or in the Remark 1/2 regime where it fails (red); the thin "
      "black bar marks where the online condition (25)-(26) / (43)-(44) fails as well "
      "(docs/design.md). The gust window is shaded.",
      panels,
      {{1, "sector (16)/(34) holds", "#f5b041", 0.32}, {2, "Remark 1/2 regime", "#a93226", 0.32},
       {3, "online condition fails", "#202020", 0.1}},
      sc, activity_end(runs, sc), end_time(runs, sc)));
}

std::vector<Job> plan_jobs(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs,
                           const ReportOptions& opt) {
  std::vector<Job> jobs;
  fig2(jobs, sc, runs);
  rotors(jobs, sc, runs, opt);
  tracking(jobs, sc, runs, opt);
  saturation_timeline(jobs, sc, runs);
  regime_timeline(jobs, sc, runs);
  return jobs;
}

std::string tsv_field(std::string s) {
  for (char& c : s)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

std::string gp_quote(const std::string& s) { return io::gnuplot_string(s); }

std::string file_slug(const std::string& name) {
  std::string s;
  for (char c : name)
    s.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' ? c : '_');
  if (s.empty() || s[0] == '.' || s[0] == '-') s = "case_" + s;
  return s;
}

int focus_case(const std::vector<sim::RunResult>& runs) {
  for (int i = static_cast<int>(runs.size()) - 1; i >= 0; --i)
    if (runs[i].case_spec.awc) return i;
  return static_cast<int>(runs.size()) - 1;
}

std::vector<FigureInfo> plan_figures(const sim::Scenario& sc,
                                     const std::vector<sim::RunResult>& runs) {
  std::vector<FigureInfo> out;
  for (const auto& j : plan_jobs(sc, runs, ReportOptions{})) out.push_back(j.info);
  return out;
}

FigureOutcome render_figures(const std::string& fig_dir, const std::string& gnuplot_exe,
                             const sim::Scenario& sc, const std::vector<sim::RunResult>& runs,
                             const ReportOptions& opt) {
  FigureOutcome res;
  io::make_directories(fig_dir);
  const std::vector<Job> jobs = plan_jobs(sc, runs, opt);
  std::set<std::string> written;
  std::vector<ProcessSpec> specs;
  for (const auto& j : jobs) {
    for (const auto& d : j.data)
      if (written.insert(d.first).second) {
        io::write_file_atomic(fig_dir + "/" + d.first, d.second);
        res.files.push_back(d.first);
      }
    const std::string gp = j.info.stem + ".gp";
    io::write_file_atomic(fig_dir + "/" + gp, script_text(j, opt));
    res.files.push_back(gp);
    // Old outputs of this figure go first (every format, not only those requested), so no
    // stale file is left beside the new script and data.
    for (const char* ext : {"png", "svg", "pdf", "log"}) {
      std::error_code ec;
      std::filesystem::remove(fig_dir + "/" + j.info.stem + "." + ext, ec);
    }
    specs.push_back({gnuplot_exe, {gp}, fig_dir, fig_dir + "/" + j.info.stem + ".log"});
  }
  int jobs_n = opt.jobs;
  if (jobs_n <= 0) jobs_n = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 4);
  std::vector<bool> timed_out;
  const std::vector<int> rc =
      specs.empty() ? std::vector<int>{} : run_processes(specs, jobs_n, &timed_out);
  std::string index;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const auto& info = jobs[i].info;
    std::vector<std::string> missing;
    for (auto f : opt.formats) {
      const std::string file = info.stem + "." + extension(f);
      std::error_code ec;
      const auto size = std::filesystem::file_size(fig_dir + "/" + file, ec);
      if (ec || size == 0) {
        missing.push_back(file);
        continue;
      }
      res.files.push_back(file);
      // cairo stamps the time of rendering: reproducible bytes.
      if (f == FigureFormat::Pdf) plot::make_pdf_reproducible(fig_dir + "/" + file);
    }
    const std::string log = fig_dir + "/" + info.stem + ".log";
    if (timed_out[i]) {
      res.warnings.push_back(fmt::format(
          "figure {} failed: gnuplot did not finish within {:g} s and was stopped (raise the "
          "limit with AWQUAD_TOOL_TIMEOUT=SECONDS); see {}{}",
          info.stem, plot::tool_timeout_s(), log, log_tail(log)));
      continue;
    }
    if (rc[i] != 0 || !missing.empty()) {
      res.warnings.push_back(fmt::format(
          "figure {} failed (gnuplot exit status {}{}); see {}{}", info.stem, rc[i],
          missing.empty() ? "" : ", missing " + fmt::format("{}", fmt::join(missing, ", ")), log,
          log_tail(log)));
      continue;
    }
    std::error_code ec;
    if (std::filesystem::file_size(log, ec) == 0 && !ec) std::filesystem::remove(log, ec);
    else if (!ec) res.files.push_back(info.stem + ".log");  // gnuplot warnings
    res.figures.push_back(info);
    index += tsv_field(info.stem) + "\t" + tsv_field(info.title) + "\t" + tsv_field(info.caption) + "\n";
  }
  io::write_file_atomic(fig_dir + "/index.tsv", index);
  res.files.push_back("index.tsv");
  return res;
}

std::vector<FigureInfo> read_figure_index(const std::string& fig_dir) {
  std::vector<FigureInfo> out;
  std::set<std::string> seen;
  // A stem names files in fig_dir: only a plain file name (no '/', no leading '.'), once each,
  // at most kMaxReportFigures of them (a hostile index.tsv must not repeat or reach out).
  const auto add = [&](FigureInfo f) {
    if (f.stem.empty() || f.stem.size() > 200 || f.stem != file_slug(f.stem)) return;
    if (out.size() >= kMaxReportFigures || !seen.insert(f.stem).second) return;
    if (f.title.size() > 4096) f.title.resize(4096);
    if (f.caption.size() > 65536) f.caption.resize(65536);
    out.push_back(std::move(f));
  };
  if (const auto text = io::read_input_file_if_present(fig_dir + "/index.tsv", "figure index",
                                                       kMaxFigureIndexBytes)) {
    std::stringstream in(*text);
    for (std::string line; std::getline(in, line);) {
      if (line.empty()) continue;
      FigureInfo f;
      std::stringstream ss(line);
      std::getline(ss, f.stem, '\t');
      std::getline(ss, f.title, '\t');
      std::getline(ss, f.caption);
      add(std::move(f));
    }
    return out;
  }
  std::error_code ec;
  std::set<std::string> stems;
  for (const auto& e : std::filesystem::directory_iterator(fig_dir, ec)) {
    const auto ext = e.path().extension().string();
    if (ext == ".svg" || ext == ".png") stems.insert(e.path().stem().string());
  }
  for (const auto& s : stems) add({s, s, ""});
  return out;
}

}  // namespace awquad::report
