#pragma once
/// @file The parts the figure files share (report/fig2_trajectories.cpp, fig3_5_rotors.cpp,
/// fig6_7_tracking.cpp, timelines.cpp; figures.cpp plans and renders them): a figure as a job
/// (its script, data files and user text), the time series of a trace as a data file, the
/// legend and axis helpers, and the case names and line styles of every figure. Internal to the
/// report library.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "awquad/plot/palette.hpp"
#include "awquad/plot/style.hpp"
#include "awquad/report/figures.hpp"
#include "awquad/sim/trace.hpp"

namespace awquad::report::fig {

using Member = double sim::TraceRow::*;

using plot::case_colour;
using plot::kRotorColours;

/// Case i's dash pattern: solid, dashed, dash-dot, ... (the dotted one is kept for commands).
std::string case_dash(std::size_t i);

/// How a run ended when it ended early: the terminal event a figure marks ("collision",
/// "flip", "divergence", "stall", "interruption"), or "" for an arrival or a timeout (the run
/// went on to its end, or stopped at the goal).
std::string terminal_event(const sim::RunResult& r);

/// True when the last row of the trace is the row of a terminal event: the state there is
/// recorded, but no control step ran (commands and applied speeds read 0). A figure holds the
/// values of the last control step there, which act until the event.
bool last_row_is_event(const sim::RunResult& r);

/// Numbers in the files gnuplot reads (number_format.hpp).
std::string num(double v);

std::optional<Member> column(const std::string& name);

struct Job {
  FigureInfo info;
  plot::FigureSize size;
  /// User text (scenario and case names) the script prints, as gnuplot string variables
  /// (name, text): the only place a figure's script holds such text (see names_block()).
  std::vector<std::pair<std::string, std::string>> names;
  std::string setup;                                      ///< settings before the terminal loop
  std::string plot;                                       ///< plot commands, run once per format
  std::vector<std::pair<std::string, std::string>> data;  ///< file name, content
};

std::string formats_string(const ReportOptions& opt);

/// The figure's user text as gnuplot string variables, each quoted by gp_quote() and printed
/// with `noenhanced` where it is used (so `_` and `^` in a name are not read as sub- and
/// superscripts). No user text goes anywhere else in a script, comments included.
std::string names_block(const Job& j);

std::string script_text(const Job& j, const ReportOptions& opt);

struct Series {
  std::string name;  ///< the trace column
  Member member;
  /// Computed by the control step (commands, applied speeds, desired values): at the row of a
  /// terminal event, where no control step ran, the previous row's value is written.
  bool from_control = false;
};

/// The value of series s at row k as a figure draws it (see Series::from_control).
double series_value(const sim::RunResult& r, const Series& s, std::size_t k);

/// A data file of time series, one index block per series (t, value), each decimated on its
/// own with M4 (first, last, min and max of each bucket of rows: exact on screen at up to
/// `buckets` pixels across).
std::string series_file(const sim::RunResult& r, const std::vector<Series>& series, int buckets,
                        const std::string& what);

bool gust_shown(const sim::Scenario& sc, double t_end);

/// gnuplot settings shading the gust window on time axes (and gust_key() names it).
std::string gust_object(const sim::Scenario& sc, double t_end);

/// The legend entry of the shaded gust window (a filled sample), or "".
std::string gust_key(const sim::Scenario& sc, double t_end);

double end_time(const std::vector<sim::RunResult>& runs, const sim::Scenario& sc);

/// A case name as a figure prints it: "case2_saturation_no_awc" -> "Case 2: saturation no AWC"
/// (words split at '_'; a leading "caseN" becomes "Case N:"; "awc" is written "AWC").
std::string display_name(const std::string& name);

/// A legend that takes `fw` x `fh` of the axes (fractions) goes to the corner of the data
/// range [x0, x1] x [y0, y1] with no data point under it; when every corner has data, the top
/// of the y range is raised so that the legend sits above the data. Returns the gnuplot corner
/// ("right top", ...) and the y range to set.
struct KeyPlace {
  std::string corner;
  double y0, y1;
};
KeyPlace place_key(const std::vector<std::array<double, 2>>& pts, double x0, double x1, double y0,
                   double y1, double fw, double fh);

/// The data range of some series over t0 <= t <= t1, padded by 6 % on each side.
std::array<double, 2> padded_range(const std::vector<std::array<double, 2>>& pts, double t0,
                                   double t1);

/// The (t, value) points of the rows a series file keeps (what the figure draws).
void add_points(std::vector<std::array<double, 2>>& pts, const sim::RunResult& r, const Series& s,
                int buckets);

/// A round tick step (1, 2 or 5 times a power of ten) giving about n ticks over span.
double nice_step(double span, int n);

// The 3D view's vertical axis is the height h = -z_W (up on the page is up in the world), but
// its tick labels read z_W itself, the coordinate of the scenario file and of the paper (z
// down): a tick at h carries the label -h. `h0`, `h1`: the axis range [m]; `step` its spacing.
std::string z_down_tics(double h0, double h1, double step);

/// The legend's share of the axes for `rows` x `cols` entries of up to `chars` characters in
/// an axes box of w_in x h_in inches (7 pt text, spacing 1).
std::array<double, 2> key_fraction(int rows, int cols, int chars, double w_in, double h_in);

/// Where the interesting part of the time axis ends: after the last rotor clipping of any case
/// and the gust, with a margin, rounded up; the run's end when that is most of the run.
double activity_end(const std::vector<sim::RunResult>& runs, const sim::Scenario& sc);

// ---- The figures, one file each: each appends its jobs ----------------------------------------

/// Fig. 2: the trajectories in 3D and seen from above (fig2_trajectories.cpp).
void fig2(std::vector<Job>& jobs, const sim::Scenario& sc, const std::vector<sim::RunResult>& runs);
/// Figs. 3-5: the rotor speeds of each case (fig3_5_rotors.cpp).
void rotors(std::vector<Job>& jobs, const sim::Scenario& sc,
            const std::vector<sim::RunResult>& runs, const ReportOptions& opt);
/// Figs. 6-7: the velocities and Euler angles of the focus case (fig6_7_tracking.cpp).
void tracking(std::vector<Job>& jobs, const sim::Scenario& sc,
              const std::vector<sim::RunResult>& runs, const ReportOptions& opt);
/// The rotor saturation timeline (timelines.cpp).
void saturation_timeline(std::vector<Job>& jobs, const sim::Scenario& sc,
                         const std::vector<sim::RunResult>& runs);
/// The Remark 1/2 regime timeline, when the trace has the regime columns (timelines.cpp).
void regime_timeline(std::vector<Job>& jobs, const sim::Scenario& sc,
                     const std::vector<sim::RunResult>& runs);

}  // namespace awquad::report::fig
