#include "awquad/study/outputs.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>

#include "awquad/io/outputs.hpp"
#include "awquad/io/process.hpp"


namespace awquad::study {

namespace {

std::string file_safe(const std::string& key) {
  std::string s;
  for (const char c : key)
    s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-') ? c : '_';
  while (!s.empty() && s.back() == '_') s.pop_back();
  return s;
}

std::string gp_string(const std::string& s) {  // a gnuplot single-quoted string
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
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

std::vector<std::string> plot_files(const SweepLayout& layout) {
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
  s += fmt::format("# awquad sweep plots for \"{}\": run `gnuplot plots.gp` in this directory.\n",
                   L.name);
  s += "# Reads results.csv (rows sorted by sample, then case: case i is every ncases-th row).\n";
  s += "set datafile separator ','\n";
  s += "set terminal pngcairo size 960,600 noenhanced font ',11'\n";
  s += "set grid\nset key outside right top\n";
  s += fmt::format("ncases = {}\narray cases[{}]\n", nc, nc);
  for (std::size_t i = 0; i < nc; ++i) s += fmt::format("cases[{}] = {}\n", i + 1, gp_string(L.case_names[i]));
  s += "outcome_code(s) = s eq 'arrived' ? 0 : s eq 'timeout' ? 1 : s eq 'collision' ? 2 : "
       "s eq 'diverged' ? 3 : s eq 'flipped' ? 4 : NaN\n";
  s += "# cases are spread vertically in the outcome plots so that equal outcomes stay visible\n";
  s += "spread(i) = 0.25 * ((i - 1) - (ncases - 1) / 2.0) / (ncases > 1 ? (ncases - 1) / 2.0 : 1)\n";
  s += fmt::format("dist_col = {}\noutcome_col = {}\ncase_col = {}\n", col_dist, col_outcome, col_case);
  for (std::size_t j = 0; j < P; ++j) {
    const ParamSpec& p = L.params[j];
    const std::size_t col = j + 2;
    const std::string safe = file_safe(p.key);
    std::string x = fmt::format("(column({}))", col);
    s += fmt::format("\n# ---- {} (column {}) ----\n", p.key, col);
    s += "unset xtics\nset xtics\nset xrange [*:*]\n";
    if (categorical(p)) {
      std::string fn = fmt::format("x{}(s) = ", j);
      std::string tics = "set xtics (";
      for (std::size_t k = 0; k < p.values.size(); ++k) {
        const std::string v = value_text(p.values[k]);
        fn += fmt::format("s eq {} ? {} : ", gp_string(v), k);
        tics += fmt::format("{}{} {}", k ? ", " : "", gp_string(v), k);
      }
      s += fn + "NaN\n" + tics + ")\n";
      s += fmt::format("set xrange [-0.5:{}.5]\n", p.values.size() - 1);
      x = fmt::format("(x{}(strcol({})))", j, col);
    }
    // Distinct dash and point types per case, so coinciding curves stay readable.
    const std::string style =
        lines ? "linespoints lw 1.5 dt i pt (4 + 2 * i) ps 1.1" : "points pt (4 + 2 * i) ps 0.9";
    s += fmt::format("set xlabel {}\n", gp_string(p.key));
    s += fmt::format("set output {}\n", gp_string("distance_vs_" + safe + ".png"));
    s += fmt::format("set title {}\n", gp_string(L.name + ": distance travelled vs " + p.key));
    s += "set ylabel 'distance [m]'\nset yrange [*:*]\nunset ytics\nset ytics\n";
    s += fmt::format(
        "plot for [i=1:ncases] 'results.csv' skip 1 every ncases::(i-1) using {}:(column(dist_col)) "
        "with {} title cases[i]\n",
        x, style);
    s += fmt::format("set output {}\n", gp_string("outcome_vs_" + safe + ".png"));
    s += fmt::format("set title {}\n", gp_string(L.name + ": outcome vs " + p.key));
    s += "set ylabel 'outcome'\nset yrange [-0.5:4.5]\n";
    s += "set ytics ('arrived' 0, 'timeout' 1, 'collision' 2, 'diverged' 3, 'flipped' 4)\n";
    s += fmt::format(
        "plot for [i=1:ncases] 'results.csv' skip 1 every ncases::(i-1) using {}:"
        "(outcome_code(strcol(outcome_col)) + spread(i)) with {} title cases[i]\n",
        x, style);
  }
  s += "set output\n";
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
  io::write_file_atomic(dir + "/plots.gp", gnuplot_script(layout));
  const std::string gnuplot = io::find_executable("gnuplot");
  if (gnuplot.empty()) {
    out.message = fmt::format(
        "gnuplot not found on PATH: plots skipped; wrote {}/plots.gp (install gnuplot, e.g. "
        "apt-get install gnuplot-nox, then run `gnuplot plots.gp` in {})",
        shown, shown);
    return out;
  }
  // gnuplot's messages go to plots.log, kept only when it has something to say.
  const std::string log = dir + "/plots.log";
  const int rc = io::run_processes({{gnuplot, {"plots.gp"}, dir, log}}, 1)[0];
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
