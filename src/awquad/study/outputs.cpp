#include "awquad/study/outputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "awquad/io/escape.hpp"
#include "awquad/plot/style.hpp"
#include "awquad/io/input_file.hpp"
#include "awquad/io/memory_budget.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/plot/process.hpp"


namespace awquad::study {

namespace {

std::string file_safe(const std::string& key) {
  std::string s;
  for (const char c : key)
    s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-') ? c : '_';
  while (!s.empty() && s.back() == '_') s.pop_back();
  return s;
}

/// The unit of a scenario key for an axis label, from its name (docs/scenario.md), or "" when
/// it has none the name tells (gains, counts, switches).
std::string param_unit(const std::string& key) {
  const std::string last = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
  auto ends = [&](const char* suf) {
    const std::string s(suf);
    return last.size() >= s.size() && last.compare(last.size() - s.size(), s.size(), s) == 0;
  };
  if (ends("_deg")) return "deg";
  if (ends("_hz")) return "Hz";
  if (ends("_m")) return "m";
  if (key.rfind("wind.", 0) == 0 && last == "magnitude") return "N";
  for (const char* s : {"t_start", "t_end", "duration", "dt"})
    if (last == s) return "s";
  for (const char* s : {"arm_length", "arrival_radius", "collision_radius", "max_distance", "radius"})
    if (last == s) return "m";
  if (last == "mass") return "kg";
  if (last == "rotor_speed_max" || last == "max_rate" || last == "reference_pole") return "rad/s";
  if (last == "max_speed") return "m/s";
  if (last == "gravity") return "m/s^2";
  return "";
}

bool categorical(const ParamSpec& p) {
  if (p.kind == ParamSpec::Kind::Uniform) return false;
  for (const Value& v : p.values)
    if (std::holds_alternative<std::string>(v) || std::holds_alternative<bool>(v)) return true;
  return false;
}

}  // namespace

SweepLayout layout_of(const Sweep& sweep) {
  SweepLayout l;
  l.name = sweep.definition().name;
  l.params = sweep.params();
  for (const auto& c : sweep.cases()) l.case_names.push_back(c.name);
  l.random = sweep.definition().random > 0;
  return l;
}

SweepLayout layout_of(const StudyDefinition& def) {
  SweepLayout l;
  l.name = def.name;
  for (const auto& t : def.params) l.params.push_back(parse_param(t));
  l.case_names = def.cases;
  l.random = def.random > 0;
  return l;
}

bool is_course_layout(const SweepLayout& layout) {
  if (layout.random || layout.params.empty() || layout.params.size() > 2) return false;
  return layout.params.back().key == "course.layout" &&
         (layout.params.size() == 1 || layout.params[0].key == "course.seed");
}

std::vector<std::string> plot_files(const SweepLayout& layout) {
  if (is_course_layout(layout)) return {"success_by_case.png", "outcomes_by_case.png"};
  std::vector<std::string> f;
  for (const ParamSpec& p : layout.params) {
    f.push_back("distance_vs_" + file_safe(p.key) + ".png");
    f.push_back("outcome_vs_" + file_safe(p.key) + ".png");
  }
  return f;
}

std::string gnuplot_script(const SweepLayout& L) {
  const std::size_t P = L.params.size();
  const std::size_t nc = L.case_names.size();
  const std::size_t col_case = P + 2, col_outcome = P + 6, col_dist = P + 7;
  // Lines join the samples of a case only when they lie along one parameter (a 1-D grid).
  const bool lines = !L.random && P == 1;
  std::string s;
  s += "# awquad sweep plots: run 'gnuplot plots.gp' in this directory.\n";
  s += "# Reads results.csv (rows sorted by sample, then case: case i is every ncases-th row).\n";
  s += plot::gnuplot_style({3.5, 2.6}, "png");
  s += "fmt = 'png'\n" + plot::gnuplot_terminals("");
  s += "set datafile separator ','\n";
  // The legend below the axes (the data can be anywhere), two columns; fixed margins keep the
  // axes the same size in every plot.
  const double key_h = 0.12 * static_cast<double>((nc + 1) / 2) + 0.06;
  s += "# The legend below the axes (the data can be anywhere); fixed margins [in].\n";
  s += fmt::format("set key at screen 0.5, screen 0.02/height_in center bottom horizontal maxcols 2\n"
                   "set lmargin at screen 0.50/width_in; set rmargin at screen 1 - 0.10/width_in\n"
                   "set tmargin at screen 1 - 0.06/height_in; set bmargin at screen {:.3f}/height_in\n",
                   0.40 + key_h);
  s += fmt::format("ncases = {}\narray cases[{}]\n", nc, nc);
  s += "# Names from the study, printed as they are (noenhanced)\n";
  for (std::size_t i = 0; i < nc; ++i) s += fmt::format("cases[{}] = {}\n", i + 1, io::gnuplot_string(L.case_names[i]));
  s += "outcome_code(s) = s eq 'arrived' ? 0 : s eq 'timeout' ? 1 : s eq 'collision' ? 2 : "
       "s eq 'diverged' ? 3 : s eq 'flipped' ? 4 : s eq 'stalled' ? 5 : NaN\n";
  s += "# cases are spread vertically in the outcome plots so that equal outcomes stay visible\n";
  s += "spread(i) = 0.25 * ((i - 1) - (ncases - 1) / 2.0) / (ncases > 1 ? (ncases - 1) / 2.0 : 1)\n";
  s += fmt::format("dist_col = {}\noutcome_col = {}\ncase_col = {}\n", col_dist, col_outcome, col_case);
  for (std::size_t j = 0; j < P; ++j) {
    const ParamSpec& p = L.params[j];
    const std::size_t col = j + 2;
    const std::string safe = file_safe(p.key);
    std::string x = fmt::format("(column({}))", col);
    s += fmt::format("\n# ---- parameter {} (column {}) ----\n", j + 1, col);
    s += "unset xtics\nset xtics in mirror scale 0.5 noenhanced\nset xrange [*:*]\n";
    if (categorical(p)) {
      std::string fn = fmt::format("x{}(s) = ", j);
      std::string tics = "set xtics (";
      for (std::size_t k = 0; k < p.values.size(); ++k) {
        const std::string v = value_text(p.values[k]);
        fn += fmt::format("s eq {} ? {} : ", io::gnuplot_string(v), k);
        tics += fmt::format("{}{} {}", k ? ", " : "", io::gnuplot_string(v), k);
      }
      s += fn + "NaN\n" + tics + ")\n";
      s += fmt::format("set xrange [-0.5:{}.5]\n", p.values.size() - 1);
      x = fmt::format("(x{}(strcol({})))", j, col);
    }
    // Distinct dash and point types per case, so coinciding curves stay readable.
    const std::string style =
        lines ? "linespoints lt i ps 0.5" : "points lt i ps 0.5";
    const std::string unit = param_unit(p.key);
    s += fmt::format("set xlabel {} noenhanced\n", io::gnuplot_string(unit.empty() ? p.key : p.key + " [" + unit + "]"));
    s += fmt::format("set output {}\n", io::gnuplot_string("distance_vs_" + safe + ".png"));
    s += "set ylabel 'distance travelled [m]'\nset yrange [*:*]\nunset ytics\nset ytics in mirror scale 0.5\n";
    s += fmt::format(
        "plot for [i=1:ncases] 'results.csv' skip 1 every ncases::(i-1) using {}:(column(dist_col)) "
        "with {} title cases[i] noenhanced\n",
        x, style);
    s += fmt::format("set output {}\n", io::gnuplot_string("outcome_vs_" + safe + ".png"));
    s += "set ylabel 'outcome'\nset yrange [-0.5:5.5]\n";
    s += "set ytics ('arrived' 0, 'timeout' 1, 'collision' 2, 'diverged' 3, 'flipped' 4, 'stalled' 5)\n";
    s += fmt::format(
        "plot for [i=1:ncases] 'results.csv' skip 1 every ncases::(i-1) using {}:"
        "(outcome_code(strcol(outcome_col)) + spread(i)) with {} title cases[i] noenhanced\n",
        x, style);
  }
  s += "set output\n";
  return s;
}

std::string course_plot_script(const SweepLayout& L, const CourseSummary& S) {
  const std::size_t nc = S.cases.size();
  std::size_t longest = 4;
  for (const CaseSummary& c : S.cases) longest = std::max(longest, c.name.size());
  // Case names under the axis: slanted when they would not fit side by side [in, 7 pt].
  const double left = 0.50, right = 0.10, box_w = 3.5 - left - right;
  const bool slant = nc > 0 && 0.05 * static_cast<double>(longest) > 0.9 * box_w / static_cast<double>(nc);
  const double names_h = slant ? std::min(1.0, 0.025 * static_cast<double>(longest) + 0.08) : 0.16;
  std::string s;
  s += "# awquad course plots: run 'gnuplot plots.gp' in this directory.\n";
  s += "# Per case: the success rate with its 95 % Wilson score interval (success_by_case.png)\n"
       "# and the shares of the outcomes (outcomes_by_case.png), from the course's summary\n"
       "# (table.csv; docs/course.md). The numbers are in the datablocks below.\n";
  s += plot::gnuplot_style({3.5, 2.4 + (names_h - 0.16)}, "png");
  s += "fmt = 'png'\n" + plot::gnuplot_terminals("");
  s += fmt::format("ncases = {}\nlayouts = {}\narray cases[{}]\n", nc, S.layouts, std::max<std::size_t>(nc, 1));
  s += "# Names from the study, printed as they are (noenhanced)\n";
  s += fmt::format("course = {}\n", io::gnuplot_string(L.name));
  for (std::size_t i = 0; i < nc; ++i)
    s += fmt::format("cases[{}] = {}\n", i + 1, io::gnuplot_string(S.cases[i].name));
  s += "# case, success rate, Wilson 95 % interval low and high [%], runs, successes\n$success << EOD\n";
  for (std::size_t i = 0; i < nc; ++i) {
    const CaseSummary& c = S.cases[i];
    s += fmt::format("{} {:.6g} {:.6g} {:.6g} {} {}\n", i + 1, 100.0 * c.rate(0), 100.0 * c.success_ci.lo,
                     100.0 * c.success_ci.hi, c.runs, c.successes);
  }
  s += "EOD\n# case, then the share of each outcome [%]:";
  for (const auto& o : course_outcomes()) s += " " + o;
  s += "\n$outcomes << EOD\n";
  for (std::size_t i = 0; i < nc; ++i) {
    s += fmt::format("{}", i + 1);
    for (std::size_t o = 0; o < course_outcomes().size(); ++o)
      s += fmt::format(" {:.6g}", 100.0 * S.cases[i].rate(o));
    s += "\n";
  }
  s += "EOD\n";
  s += fmt::format(
      "set lmargin at screen {}/width_in; set rmargin at screen 1 - {}/width_in\n"
      "set tmargin at screen 1 - 0.30/height_in; set bmargin at screen {:.3f}/height_in\n",
      left, right, 0.30 + names_h);
  s += "set xrange [0.5:ncases + 0.5]\nset grid noxtics\nunset mxtics\n";
  std::string tics;
  for (std::size_t i = 0; i < nc; ++i) tics += fmt::format("{}cases[{}] {}", i ? ", " : "", i + 1, i + 1);
  s += std::string("set xtics scale 0 noenhanced") + (slant ? " rotate by 30 right" : "") + "\n";
  s += "set xtics (" + tics + ")   # the case names under their bars\n";
  s += "set xlabel sprintf('case (%s: %d layouts)', course, layouts) noenhanced offset 0, 0.2\n";
  s += "set key at screen 0.5, screen 1 - 0.03/height_in center top horizontal maxcols 3 noenhanced\n";
  s += "\nset output 'success_by_case.png'\n"
       "set ylabel 'success rate [%]'\nset yrange [0:100]\nset ytics 20\nset mytics 2\n"
       "plot $success using 1:2:3:4 with yerrorbars lw 1 pt 7 ps 0.7 "
       "lc rgb '#0b3c8c' title 'success rate, 95 % Wilson score interval', \\\n"
       "     $success using 1:4:(sprintf('%.0f %% [%.0f, %.0f]', $2, $3, $4)) with labels offset "
       "0, 0.6 font ',7' notitle\n";
  // Stacked bars: arrived first (bottom), then the failures; fills told apart in greyscale;
  // an outcome no run had is left out (no bar, no legend entry).
  const char* const fills[6] = {"fillcolor rgb '#0b3c8c' fillstyle solid 1.0",
                                "fillcolor rgb '#c0392b' fillstyle solid 1.0",
                                "fillcolor rgb '#f5b041' fillstyle pattern 4",
                                "fillcolor rgb '#6a3d9a' fillstyle pattern 2",
                                "fillcolor rgb '#202020' fillstyle solid 1.0",
                                "fillcolor rgb '#b9bec5' fillstyle solid 1.0"};
  s += "\nset output 'outcomes_by_case.png'\n"
       "set ylabel 'share of the runs [%]'\nset yrange [0:100]\nset ytics 20\nset mytics 2\n"
       "set style fill border lc rgb 'black'\nset boxwidth 0.5\n"
       "set key maxcols 6\n";
  s += "plot NaN notitle";
  for (std::size_t o = 0; o < course_outcomes().size(); ++o) {
    std::size_t runs_with_o = 0;
    for (const CaseSummary& c : S.cases) runs_with_o += c.outcome_counts[o];
    if (runs_with_o == 0) continue;
    // Column 2 is the first outcome: bar o spans the sum of the shares before it to that plus its own.
    std::string below = "0";
    for (std::size_t q = 0; q < o; ++q) below += fmt::format("+${}", q + 2);
    s += fmt::format("{}$outcomes using 1:(${} > 0 ? ({})+${}/2.0 : NaN):(0.25):(${}/2.0) with "
                     "boxxyerror lw 0.5 dt 1 lc rgb 'black' {} title '{}'",
                     ", \\\n     ", o + 2, below, o + 2, o + 2,
                     fills[o], course_outcomes()[o]);
  }
  s += "\nset output\n";
  return s;
}

void write_sweep_files(const std::string& dir, const std::string& header,
                       const std::vector<std::string>& rows, const std::string& sweep_toml,
                       const std::string& scenario_toml) {
  io::make_directories(dir);
  std::size_t size = header.size();
  for (const auto& r : rows) size += r.size();
  std::string csv;
  csv.reserve(size);
  csv += header;
  for (const auto& r : rows) csv += r;
  io::write_file_atomic(dir + "/results.csv", csv);
  io::write_file_atomic(dir + "/scenario.toml", scenario_toml);
  // Last: a sweep.toml means the directory is complete (awquad merge checks it).
  io::write_file_atomic(dir + "/sweep.toml", sweep_toml);
}

PlotOutcome make_plots(const std::string& dir, const SweepLayout& layout,
                       const std::string& shown_dir) {
  const std::string& shown = shown_dir.empty() ? dir : shown_dir;
  PlotOutcome out;
  if (layout.params.empty()) {
    out.message = "no swept parameter: no plots";
    return out;
  }
  std::string script;
  if (is_course_layout(layout)) {
    try {
      const CourseSummary summary = summarize_course(
          io::read_input_file(dir + "/results.csv", "results.csv", io::memory_budget_bytes()));
      if (summary.cases.empty()) {
        out.message = "no course plots: results.csv has no runs";
        return out;
      }
      script = course_plot_script(layout, summary);
    } catch (const std::exception& e) {
      out.message = fmt::format("warning: no course plots: {}", e.what());
      return out;
    }
  } else {
    script = gnuplot_script(layout);
  }
  io::write_file_atomic(dir + "/plots.gp", script);
  const std::string gnuplot = plot::find_executable("gnuplot");
  if (gnuplot.empty()) {
    out.message = fmt::format(
        "gnuplot not found on PATH: plots skipped; wrote {}/plots.gp (install gnuplot, e.g. "
        "apt-get install gnuplot-nox, then run `gnuplot plots.gp` in {})",
        shown, shown);
    return out;
  }
  // gnuplot's messages go to plots.log, kept only when it has something to say.
  const std::string log = dir + "/plots.log";
  const int rc = plot::run_processes({{gnuplot, {"plots.gp"}, dir, log}}, 1)[0];
  std::error_code ec;
  const bool quiet = std::filesystem::file_size(log, ec) == 0 && !ec;
  if (quiet) std::filesystem::remove(log, ec);
  if (rc != 0) {
    out.message = fmt::format("warning: gnuplot failed on {}/plots.gp (exit status {}{}); the "
                              "results are complete, the plots may be missing",
                              shown, rc, quiet ? "" : ", see " + shown + "/plots.log");
    return out;
  }
  out.made = true;
  out.message = fmt::format("plots: {}/{{", shown);
  const auto files = plot_files(layout);
  for (std::size_t i = 0; i < files.size(); ++i) out.message += (i ? "," : "") + files[i];
  out.message += "}";
  return out;
}

}  // namespace awquad::study
