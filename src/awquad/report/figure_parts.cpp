#include "awquad/report/figure_parts.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "awquad/io/escape.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/report/geometry.hpp"
#include "awquad/report/number_format.hpp"
#include "awquad/version.hpp"

namespace awquad::report::fig {

std::string case_dash(std::size_t i) { return plot::dash_pattern(i % (plot::kDashPatterns - 1)); }

std::string terminal_event(const sim::RunResult& r) {
  switch (r.metrics.outcome) {
    case sim::Outcome::Collision:
      return "collision";
    case sim::Outcome::Flipped:
      return "flip";
    case sim::Outcome::Diverged:
      return "divergence";
    case sim::Outcome::Stalled:
      return "stall";
    case sim::Outcome::Interrupted:
      return "interruption";
    default:
      return "";
  }
}

bool last_row_is_event(const sim::RunResult& r) {
  return !terminal_event(r).empty() && r.trace.size() >= 2;
}

std::string num(double v) { return data_number(v); }

std::optional<Member> column(const std::string& name) {
  for (const auto& c : sim::trace_columns())
    if (name == c.name) return c.member;
  return std::nullopt;
}

std::string formats_string(const ReportOptions& opt) {
  std::string s;
  for (auto f : opt.formats) s += (s.empty() ? "" : " ") + std::string(extension(f));
  return s;
}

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

double series_value(const sim::RunResult& r, const Series& s, std::size_t k) {
  if (s.from_control && k + 1 == r.trace.size() && last_row_is_event(r))
    return r.trace[k - 1].*(s.member);
  return r.trace[k].*(s.member);
}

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
                                           "each)",
                                           buckets)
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

std::string gust_object(const sim::Scenario& sc, double t_end) {
  if (!gust_shown(sc, t_end)) return "";
  return fmt::format(
      "# The wind gust window, shaded (and in the legend as 'gust')\n"
      "gust_colour = '#e3e3e3'\n"
      "set object 1 rect from {}, graph 0 to {}, graph 1 behind fillcolor rgb gust_colour "
      "fillstyle solid 1.0 noborder\n",
      num(sc.wind.t_start_s), num(std::min(sc.wind.t_end_s, t_end)));
}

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

void add_points(std::vector<std::array<double, 2>>& pts, const sim::RunResult& r, const Series& s,
                int buckets) {
  for (std::size_t k : m4_rows(r.trace, {s.member}, buckets))
    pts.push_back({r.trace[k].t, series_value(r, s, k)});
}

double nice_step(double span, int n) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / n, mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * mag;
}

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

std::array<double, 2> key_fraction(int rows, int cols, int chars, double w_in, double h_in) {
  const double line_in = 8.4 / 72.0, char_in = 3.6 / 72.0, sample_in = 0.40;
  const double w = cols * (sample_in + (chars + 2) * char_in) + 0.08;
  const double h = rows * line_in + 0.10;
  return {std::min(1.0, w / w_in), std::min(0.9, h / h_in)};
}

}  // namespace awquad::report::fig
