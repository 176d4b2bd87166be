#include "awquad/report/report.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>

#include "awquad/control/controller_registry.hpp"
#include "awquad/io/escape.hpp"
#include "awquad/io/input_file.hpp"
#include "awquad/io/mat_file.hpp"
#include "awquad/io/memory_budget.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/io/data_dir.hpp"
#include "awquad/plot/process.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/names.hpp"
#include "awquad/math/user_text.hpp"
#include "awquad/report/figures.hpp"
#include "awquad/report/html.hpp"
#include "awquad/report/video.hpp"

namespace awquad::report {

namespace {

const char* kInstallGnuplot =
    "install it with `sudo apt-get install gnuplot-nox` (or ./scripts/install-deps.sh), or point "
    "$AWQUAD_GNUPLOT at it";

class Messages {
 public:
  Messages(ReportResult& r, std::ostream* os) : r_(r), os_(os) {}
  void note(const std::string& s) {
    r_.notes.push_back(s);
    if (os_) *os_ << "awquad: note: " << s << "\n";
  }
  void warn(const std::string& s) {
    r_.warnings.push_back(s);
    if (os_) *os_ << "awquad: warning: " << s << "\n";
  }

 private:
  ReportResult& r_;
  std::ostream* os_;
};

/// The file, "" when there is none; anything but a regular file within max_bytes is an
/// InputError (io::read_input_file: never waits on a FIFO, never reads a device).
std::string read_text(const std::string& path, std::string_view what,
                      std::uint64_t max_bytes = io::kMaxTextInputBytes) {
  return io::read_input_file_if_present(path, what, max_bytes).value_or(std::string());
}

/// DIR/figures must be a directory of DIR's own, or absent: a symbolic link (or a file, FIFO,
/// ...) planted there would have the figures written into, and read from, wherever it points.
void check_figures_dir(const std::string& dir) {
  const std::string fig = dir + "/figures";
  struct stat st {};
  if (::lstat(fig.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw io::OutputError(
        fmt::format("{}: cannot inspect: {}", user_text(fig), std::strerror(errno)));
  }
  if (S_ISDIR(st.st_mode)) return;
  throw io::OutputError(fmt::format(
      "{}: is {}; awquad report reads and writes figures only in a real directory there, never "
      "through a link: remove it (or rerun `awquad paper --out {}`)",
      user_text(fig), S_ISLNK(st.st_mode) ? "a symbolic link" : "not a directory", user_text(dir)));
}

bool any_trace(const std::vector<sim::RunResult>& runs) {
  for (const auto& r : runs)
    if (!r.trace.empty()) return true;
  return false;
}

/// Renders the figures into dir/figures; returns false (with a warning) when they are skipped.
/// `shown` is the directory named in the messages (dir itself unless dir is a staging area).
bool figures_step(const std::string& dir, const std::string& shown, const sim::Scenario& sc,
                  const std::vector<sim::RunResult>& runs, const ReportOptions& opt,
                  ReportResult& res, Messages& msg) {
  if (opt.formats.empty()) {
    msg.warn("figures skipped: no figure format requested");
    return false;
  }
  if (!any_trace(runs)) {
    msg.warn("figures skipped: the runs have no traces (--no-trace)");
    return false;
  }
  const std::string gp = find_gnuplot(opt);
  if (gp.empty()) {
    const std::string want = opt.gnuplot.empty()
                                 ? (std::getenv("AWQUAD_GNUPLOT") ? std::getenv("AWQUAD_GNUPLOT") : "gnuplot")
                                 : opt.gnuplot;
    msg.warn(fmt::format("figures skipped: gnuplot ({}) not found; {}", want, kInstallGnuplot));
    return false;
  }
  const FigureOutcome fo = render_figures(dir + "/figures", gp, sc, runs, opt);
  for (const auto& f : fo.files) res.files.push_back("figures/" + f);
  for (const auto& w : fo.warnings) msg.warn(w);
  msg.note(fmt::format("{} figure(s) in {}/figures/ (png, svg, pdf, with their .gp scripts and data)",
                       fo.figures.size(), shown));
  return fo.warnings.empty();
}

/// Writes dir/report.html; throws OutputError when plotly.min.js is missing and `required`.
bool html_step(const std::string& dir, const std::string& shown, const sim::Scenario& sc,
               const std::vector<sim::RunResult>& runs, const std::string& scenario_toml,
               const std::string& table_md, std::vector<std::string> notes,
               const ReportOptions& opt, bool required, ReportResult& res, Messages& msg) {
  const std::string js_path = plotly_js_path(opt);
  std::string js;
  try {
    if (!js_path.empty()) js = read_text(js_path, "plotly.min.js", kMaxPlotlyJsBytes);
  } catch (const InputError& e) {
    if (required) throw;
    msg.warn(fmt::format("report.html not written: {}", e.what()));
    return false;
  }
  if (js.empty()) {
    const std::string why = fmt::format(
        "report.html not written: plotly.min.js not found at \"{}\"; run ./scripts/install-deps.sh "
        "(npm ci in third_party/), or set $AWQUAD_PLOTLY_JS to a plotly.js-dist-min "
        "plotly.min.js",
        js_path);
    if (required) throw io::OutputError(why);
    msg.warn(why);
    return false;
  }
  HtmlInput in;
  in.scenario = &sc;
  in.runs = &runs;
  in.scenario_toml = scenario_toml;
  in.table_md = table_md;
  in.fig_dir = dir + "/figures";
  in.figures = read_figure_index(in.fig_dir);
  in.plotly_js = js;
  if (!any_trace(runs)) notes.push_back("No traces: the 3D view shows the obstacles only.");
  in.notes = std::move(notes);
  io::write_file_atomic(dir + "/report.html", build_html(in));
  res.files.push_back("report.html");
  msg.note(fmt::format("report: {}/report.html", shown));
  return true;
}

// ---- Reading a run directory back --------------------------------------------------------------

sim::Outcome parse_outcome(const std::string& s, const std::string& where) {
  for (auto o : {sim::Outcome::Arrived, sim::Outcome::Timeout, sim::Outcome::Collision,
                 sim::Outcome::Diverged, sim::Outcome::Flipped, sim::Outcome::Stalled})
    if (s == sim::to_string(o)) return o;
  throw InputError(fmt::format("{}: unknown outcome \"{}\"", where, s));
}

/// The runs (case specs and metrics) from table.csv, matched to the scenario's cases.
std::vector<sim::RunResult> read_table_csv(const std::string& path, const sim::Scenario& sc) {
  if (!std::filesystem::exists(path))
    throw InputError(fmt::format("{}: missing or empty (not a run directory?)", path));
  const std::string text = io::read_input_file(path, "table", io::memory_budget_bytes());
  if (text.empty()) throw InputError(fmt::format("{}: missing or empty (not a run directory?)", path));
  // RFC 4180 records (io::csv_line): a quoted field may hold ',', '"' and newlines.
  const std::vector<std::string> records = io::csv_records(text);
  const auto split = [&](std::size_t k) {
    try {
      return io::split_csv_line(records[k]);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}:{}: {}", path, k + 1, e.what()));
    }
  };
  const auto header = split(0);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* need : {"case", "distance_m", "outcome"})
    if (!col.count(need)) throw InputError(fmt::format("{}: no column \"{}\"", path, need));
  std::vector<sim::RunResult> runs;
  for (std::size_t k = 1; k < records.size(); ++k) {
    if (records[k].empty()) continue;
    const auto cells = split(k);
    const std::string where = fmt::format("{}:{}", path, k + 1);
    auto cell = [&](const char* name) -> std::string {
      auto it = col.find(name);
      return it != col.end() && it->second < cells.size() ? cells[it->second] : std::string();
    };
    auto number = [&](const char* name) -> std::optional<double> {
      const std::string c = cell(name);
      if (c.empty()) return std::nullopt;
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      if (end == c.c_str()) throw InputError(fmt::format("{}: {}: not a number: \"{}\"", where, name, c));
      return v;
    };
    sim::RunResult r;
    r.case_spec.name = cell("case");
    // The name becomes a path (<case>/trace.csv): only a safe name (docs/scenario.md).
    if (const std::string bad = name_problem(r.case_spec.name); !bad.empty())
      throw InputError(fmt::format("{}: case \"{}\": {}", where, user_text(r.case_spec.name), bad));
    // The scenario's case (saturation, awc, paper distance), else what the table says.
    bool found = false;
    for (const auto& cs : sc.cases)
      if (cs.name == r.case_spec.name) r.case_spec = cs, found = true;
    if (!found) {
      r.case_spec.saturation = number("saturation").value_or(1.0) != 0.0;
      r.case_spec.awc = number("awc").value_or(1.0) != 0.0;
      r.case_spec.paper_distance_m = number("paper_distance_m");
    }
    auto& m = r.metrics;
    m.outcome = parse_outcome(cell("outcome"), where);
    m.distance_m = number("distance_m").value_or(0.0);
    m.end_time_s = number("end_time_s").value_or(0.0);
    m.arrival_time_s = number("arrival_time_s");
    m.distance_at_arrival_m = number("distance_at_arrival_m");
    m.min_clearance_m = number("min_clearance_m").value_or(0.0);
    m.peak_rotor_speed_cmd = number("peak_rotor_speed_cmd").value_or(0.0);
    m.peak_rotor_speed = number("peak_rotor_speed_applied").value_or(0.0);
    m.saturated_percent = number("saturated_percent").value_or(0.0);
    m.final_goal_distance_m = number("final_goal_distance_m").value_or(0.0);
    // What the controller that flew applied: table.csv's awc column (io::table_csv).
    m.paper_controller = sc.controller_choice.kind == control::kPaperControllerKind;
    const control::AntiWindup asked = r.case_spec.antiwindup_scheme();
    const std::optional<double> awc = number("awc");
    m.antiwindup = !awc ? asked
                   : *awc == 0.0 ? control::AntiWindup::None
                   : asked != control::AntiWindup::None ? asked
                                                        : control::AntiWindup::StaticAwc;
    runs.push_back(std::move(r));
  }
  return runs;
}

}  // namespace

const char* extension(FigureFormat f) {
  switch (f) {
    case FigureFormat::Png: return "png";
    case FigureFormat::Svg: return "svg";
    case FigureFormat::Pdf: return "pdf";
  }
  return "png";
}

std::string plotly_js_path(const ReportOptions& options) {
  if (!options.plotly_js.empty()) return options.plotly_js;
  if (const char* e = std::getenv("AWQUAD_PLOTLY_JS"); e && *e) return e;
  return io::data_dir() + "/plotly.min.js";
}

namespace {
/// A tool: the option's name or path, else $env, else `fallback`, resolved on PATH.
std::string find_tool(const std::string& option, const char* env, const char* fallback) {
  std::string name = option;
  if (name.empty()) {
    const char* e = std::getenv(env);
    name = e && *e ? e : fallback;
  }
  return plot::find_executable(name);
}
}  // namespace

std::string find_gnuplot(const ReportOptions& options) {
  return find_tool(options.gnuplot, "AWQUAD_GNUPLOT", "gnuplot");
}

std::string find_ffmpeg(const ReportOptions& options) {
  return find_tool(options.ffmpeg, "AWQUAD_FFMPEG", "ffmpeg");
}

std::string video_unavailable(const ReportOptions& options) {
  if (find_ffmpeg(options).empty())
    return "--video needs ffmpeg, which is not installed: install it with `sudo apt-get install "
           "ffmpeg` (or ./scripts/install-deps.sh), or point $AWQUAD_FFMPEG at it";
  if (find_gnuplot(options).empty())
    return std::string("--video needs gnuplot to draw the frames: ") + kInstallGnuplot;
  return "";
}

namespace {

bool video_step(const std::string& dir, const sim::Scenario& sc,
                const std::vector<sim::RunResult>& runs, const ReportOptions& opt, Messages& msg) {
  if (const std::string why = video_unavailable(opt); !why.empty()) {
    msg.warn("video skipped: " + why);
    return false;
  }
  if (!any_trace(runs)) {
    msg.warn("video skipped: the runs have no traces (--no-trace)");
    return false;
  }
  VideoRequest vr;
  vr.work_dir = dir;
  vr.mp4_path = opt.video;
  vr.gnuplot = find_gnuplot(opt);
  vr.ffmpeg = find_ffmpeg(opt);
  const VideoOutcome v = write_video(vr, sc, runs);
  if (v.written) msg.note(v.message);
  else msg.warn("video skipped: " + v.message);
  return v.written;
}

}  // namespace

ReportResult write_all(const ReportRequest& req) {
  if (!req.scenario || !req.runs) throw std::invalid_argument("report::write_all: scenario and runs are required");
  ReportResult res;
  Messages msg(res, req.messages);
  const auto& opt = req.options;
  const sim::Scenario& sc = *req.scenario;
  const auto& runs = *req.runs;
  const std::string& shown = req.shown_dir.empty() ? req.out_dir : req.shown_dir;
  io::make_directories(req.out_dir);
  if (opt.mat) {
    io::write_results_mat(req.out_dir + "/results.mat", sc, runs, opt.trace_every);
    res.files.push_back("results.mat");
    msg.note(fmt::format("MATLAB file: {}/results.mat (one struct per case, and summary)", shown));
  }
  auto stopped = [&](const char* what) {
    if (!req.stop_requested || !req.stop_requested->load()) return false;
    msg.warn(fmt::format("{} skipped: interrupted", what));
    return true;
  };
  if (opt.figures && !stopped("figures"))
    res.figures_written = figures_step(req.out_dir, shown, sc, runs, opt, res, msg);
  if (opt.html && !stopped("report.html"))
    res.html_written = html_step(req.out_dir, shown, sc, runs, io::write_scenario(sc),
                                 io::table_markdown(sc, runs), {}, opt, false, res, msg);
  if (!opt.video.empty() && !stopped("video"))
    res.video_written = video_step(req.out_dir, sc, runs, opt, msg);
  return res;
}

ReportResult write_report_from_dir(const std::string& dir, const ReportOptions& options,
                                   bool render_figures, std::ostream* messages) {
  ReportResult res;
  Messages msg(res, messages);
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw InputError(fmt::format("{}: not a directory", dir));
  check_figures_dir(dir);
  const std::string toml_path = dir + "/scenario.toml";
  if (!fs::exists(toml_path))
    throw InputError(fmt::format("{}: missing (run `awquad paper --out {}` first)", toml_path, dir));
  const sim::Scenario sc = io::load_scenario(toml_path);
  std::vector<sim::RunResult> runs = read_table_csv(dir + "/table.csv", sc);
  std::vector<std::string> notes;

  // Traces: <case>/trace.csv, else results.mat.
  std::vector<io::MatCaseEntry> mat_index;
  const std::string mat = dir + "/results.mat";
  if (fs::exists(mat)) {
    try {
      mat_index = io::read_mat_case_index(mat);
    } catch (const InputError& e) {
      msg.warn(e.what());
    }
  }
  std::vector<std::string> without;
  // The memory budget (io::memory_budget_bytes) bounds what the traces hold: each file's text is
  // read only within what is left of it, and its rows are counted against it before parsing.
  const std::uint64_t budget = io::memory_budget_bytes();
  std::uint64_t held = 0;  // what the parsed traces so far hold [bytes]
  for (auto& r : runs) {
    const std::string csv = dir + "/" + r.case_spec.name + "/trace.csv";
    if (fs::exists(csv)) {
      const auto over = [&](std::uint64_t need) {
        throw InputError(fmt::format(
            "{}: reading the traces of {} would need about {} of memory, more than the memory "
            "budget of {}; raise the budget with AWQUAD_MEMORY_BUDGET (e.g. "
            "AWQUAD_MEMORY_BUDGET=16G)",
            user_text(csv), user_text(dir), io::bytes_text(need), io::bytes_text(budget)));
      };
      std::uint64_t text_bytes = 0;
      {
        struct stat st {};
        if (::stat(csv.c_str(), &st) == 0 && S_ISREG(st.st_mode))
          text_bytes = static_cast<std::uint64_t>(st.st_size);
      }
      if (held + text_bytes > budget) over(held + text_bytes);
      const std::string text = io::read_input_file(csv, "trace", budget - held);
      const auto rows = static_cast<std::uint64_t>(std::count(text.begin(), text.end(), '\n'));
      // Four times the parsed rows: the trace and what the report builds from it (measured: a
      // 280 MB trace.csv of 200 000 rows peaked at 746 MB resident; this counts 850 MB).
      const std::uint64_t parsed = 4 * rows * sizeof(sim::TraceRow);
      if (held + text.size() + parsed > budget) over(held + text.size() + parsed);
      held += parsed;
      r.trace = io::parse_trace_csv(text, csv);
      continue;
    }
    bool done = false;
    for (const auto& e : mat_index)
      if (e.name == r.case_spec.name) {
        r.trace = io::read_mat_trace(mat, e.variable);
        done = true;
      }
    if (!done) without.push_back(r.case_spec.name);
  }
  if (!without.empty()) {
    const std::string w = fmt::format("no trace for {} (neither <case>/trace.csv nor results.mat)",
                                      fmt::join(without, ", "));
    msg.warn(w);
    notes.push_back(w);
  }

  const bool have_figures = !read_figure_index(dir + "/figures").empty();
  if (render_figures || (!have_figures && !find_gnuplot(options).empty()))
    res.figures_written = figures_step(dir, dir, sc, runs, options, res, msg);

  std::string table_md = read_text(dir + "/table.md", "table");
  if (table_md.empty()) table_md = io::table_markdown(sc, runs);
  res.html_written = html_step(dir, dir, sc, runs, read_text(toml_path, "scenario file"), table_md,
                               notes, options, true, res, msg);
  if (!options.video.empty()) res.video_written = video_step(dir, sc, runs, options, msg);
  return res;
}

}  // namespace awquad::report
