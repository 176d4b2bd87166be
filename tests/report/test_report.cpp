// Figures (gnuplot), report.html and the helpers behind them.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "awquad/io/mat_file.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/plot/palette.hpp"
#include "awquad/plot/process.hpp"
#include "awquad/plot/style.hpp"
#include "awquad/report/figures.hpp"
#include "awquad/report/geometry.hpp"
#include "awquad/report/html.hpp"
#include "awquad/report/playback.hpp"
#include "awquad/report/report.hpp"
#include "awquad/report/video.hpp"
#include "awquad/world/world.hpp"
#include "test_support.hpp"

namespace awquad::report {
namespace {

namespace fs = std::filesystem;
using test::read_file;
using plot::find_executable;
using plot::run_processes;

bool safe_name(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
}

bool gnuplot_present() { return !find_gnuplot(ReportOptions{}).empty(); }
bool plotly_present() { return fs::exists(plotly_js_path(ReportOptions{})); }

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

// The figures for the short paper run: every planned figure in PNG, SVG and PDF, each valid and
// not blank, with its script and data beside it; then report.html over them.
TEST(Figures, RenderedFilesAreValidAndNotBlank) {
  if (!gnuplot_present())
    GTEST_SKIP() << "gnuplot not found: install it (sudo apt-get install gnuplot-nox, or "
                    "./scripts/install-deps.sh) to run this test";
  const std::string dir = test::fresh_dir("figures");
  ReportRequest req;
  req.out_dir = dir;
  req.scenario = &test::short_scenario();
  req.runs = &test::short_runs();
  req.options.html = plotly_present();
  const ReportResult res = write_all(req);
  for (const auto& w : res.warnings) ADD_FAILURE() << "warning: " << w;
  EXPECT_TRUE(res.figures_written);

  const auto planned = plan_figures(*req.scenario, *req.runs);
  std::set<std::string> stems;
  for (const auto& f : planned) stems.insert(f.stem);
  // Fig. 2 (3D and top), Figs. 3-5, Figs. 6-7 and the saturation timeline at least.
  for (const char* s : {"fig2_trajectories_3d", "fig2_trajectories_top", "fig6_velocities",
                        "fig7_euler", "saturation_timeline"})
    EXPECT_TRUE(stems.count(s)) << s;
  for (const auto& r : *req.runs) {
    bool found = false;
    for (const auto& s : stems) found |= s.find("rotors_" + r.case_spec.name) != std::string::npos;
    EXPECT_TRUE(found) << "no rotor figure for " << r.case_spec.name;
  }

  for (const auto& f : planned) {
    SCOPED_TRACE(f.stem);
    const std::string base = dir + "/figures/" + f.stem;
    // PNG: signature, size, decoded pixels with many colours (a blank or single-line plot has
    // a handful).
    const std::string png = read_file(base + ".png");
    test::PngInfo info;
    EXPECT_EQ(test::check_png(png, &info), "");
    EXPECT_GT(png.size(), 10000u);
    EXPECT_GE(info.width, 600u);
    EXPECT_GE(info.height, 250u);
    EXPECT_GT(info.distinct_colours, 20u);
    // SVG: an XML document with an <svg> root and many paths.
    const std::string svg = read_file(base + ".svg");
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
    EXPECT_NE(svg.find("<svg"), std::string::npos);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    EXPECT_GT(count(svg, "<path"), 10u);
    EXPECT_EQ(count(svg, "<g"), count(svg, "</g>"));
    // PDF: header, trailer, at least one page.
    const std::string pdf = read_file(base + ".pdf");
    EXPECT_EQ(pdf.rfind("%PDF-", 0), 0u);
    EXPECT_NE(pdf.find("%%EOF", pdf.size() > 64 ? pdf.size() - 64 : 0), std::string::npos);
    EXPECT_NE(pdf.find("/Type /Page"), std::string::npos);
    EXPECT_GT(pdf.size(), 5000u);
    // The editable script and its data.
    const std::string gp = read_file(base + ".gp");
    EXPECT_NE(gp.find("gnuplot " + f.stem + ".gp"), std::string::npos);
    std::set<std::string> data;  // every 'name.dat' the script reads
    for (auto e = gp.find(".dat'"); e != std::string::npos; e = gp.find(".dat'", e + 1)) {
      const auto b = gp.rfind('\'', e);
      if (b != std::string::npos && safe_name(gp.substr(b + 1, e + 3 - b))) data.insert(gp.substr(b + 1, e + 3 - b));
    }
    EXPECT_FALSE(data.empty());
    for (const auto& d : data) EXPECT_TRUE(fs::file_size(dir + "/figures/" + d) > 0) << d;
  }

  // Re-running a script by hand (the restyling workflow) works from the figures folder.
  const std::string gp = find_gnuplot(ReportOptions{});
  fs::remove(dir + "/figures/fig7_euler.png");
  EXPECT_EQ(run_processes({{gp, {"fig7_euler.gp"}, dir + "/figures", dir + "/rerun.log"}}, 1)[0], 0);
  EXPECT_TRUE(fs::exists(dir + "/figures/fig7_euler.png"));

  if (req.options.html) {
    const std::string html = read_file(dir + "/report.html");
    for (const auto& f : planned)
      EXPECT_NE(html.find("id=\"fig-" + f.stem + "\""), std::string::npos) << f.stem;
  }
}

TEST(Figures, MissingGnuplotIsAClearWarningNotAFailure) {
  const std::string dir = test::fresh_dir("no_gnuplot");
  ReportRequest req;
  req.out_dir = dir;
  req.scenario = &test::short_scenario();
  req.runs = &test::short_runs();
  req.options.gnuplot = dir + "/no/such/gnuplot";
  req.options.html = plotly_present();
  ReportResult res;
  ASSERT_NO_THROW(res = write_all(req));
  EXPECT_FALSE(res.figures_written);
  ASSERT_EQ(res.warnings.size(), 1u);
  EXPECT_NE(res.warnings[0].find("gnuplot"), std::string::npos);
  EXPECT_NE(res.warnings[0].find("apt-get install gnuplot-nox"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir + "/figures"));
  if (plotly_present()) {
    EXPECT_TRUE(res.html_written);
    EXPECT_NE(read_file(dir + "/report.html").find("No figures"), std::string::npos);
  }
}

TEST(Figures, NoTracesSkipsTheFigures) {
  auto runs = test::short_runs();
  for (auto& r : runs) r.trace.clear();
  ReportRequest req;
  req.out_dir = test::fresh_dir("no_traces");
  req.scenario = &test::short_scenario();
  req.runs = &runs;
  req.options.html = false;
  const ReportResult res = write_all(req);
  ASSERT_EQ(res.warnings.size(), 1u);
  EXPECT_NE(res.warnings[0].find("no traces"), std::string::npos);
}

TEST(Figures, AStopRequestSkipsTheRest) {
  std::atomic<bool> stop{true};
  ReportRequest req;
  req.out_dir = test::fresh_dir("stopped");
  req.scenario = &test::short_scenario();
  req.runs = &test::short_runs();
  req.stop_requested = &stop;
  const ReportResult res = write_all(req);
  ASSERT_EQ(res.warnings.size(), 2u);
  EXPECT_NE(res.warnings[0].find("interrupted"), std::string::npos);
  EXPECT_FALSE(fs::exists(req.out_dir + "/figures"));
  EXPECT_FALSE(fs::exists(req.out_dir + "/report.html"));
}

TEST(Figures, AnyCaseNamesAndObstaclesArePlanned) {
  sim::Scenario sc = test::short_scenario();
  sc.obstacles.push_back(world::Box{Vec3(2.0, -1.0, 2.0), Vec3(0.5, 0.5, 1.0)});
  sc.obstacles.push_back(world::Sphere{Vec3(3.0, 1.0, 2.0), 0.3});
  std::vector<sim::RunResult> runs(6);
  runs[0].case_spec = {"it's a \"quoted\" case; rm -rf /", true, false, std::nullopt};
  runs[1].case_spec = {"plain", true, true, std::nullopt};
  runs[2].case_spec = {"x", false, false, std::nullopt};
  runs[3].case_spec = {"a b", true, false, std::nullopt};
  runs[4].case_spec = {"a_b", true, false, std::nullopt};  // the same file slug as "a b"
  runs[5].case_spec = {"ω ünïcode", true, true, 12.0};
  for (auto& r : runs)
    for (int k = 0; k < 50; ++k) {
      sim::TraceRow row{};
      row.t = 0.01 * k;
      row.x = 0.05 * k;
      row.w1_cmd = k % 10 == 0 ? 700.0 : 300.0;
      r.trace.push_back(row);
    }
  const auto figs = plan_figures(sc, runs);
  std::set<std::string> stems;
  for (const auto& f : figs) {
    EXPECT_TRUE(safe_name(f.stem)) << f.stem;
    stems.insert(f.stem);
  }
  EXPECT_EQ(stems.size(), figs.size());  // unique file names
  EXPECT_TRUE(stems.count("fig6_velocities"));
  EXPECT_NE(figs.back().caption.find("saturation"), std::string::npos);
  if (gnuplot_present()) {
    ReportRequest req;
    req.out_dir = test::fresh_dir("odd_names");
    req.scenario = &sc;
    req.runs = &runs;
    req.options.html = false;
    req.options.formats = {FigureFormat::Png};
    const ReportResult res = write_all(req);
    for (const auto& w : res.warnings) ADD_FAILURE() << w;
    EXPECT_TRUE(fs::exists(req.out_dir + "/figures/fig3_rotors_it_s_a__quoted__case__rm_-rf__.png"));
  }
}

TEST(Gnuplot, QuotingAndSlugs) {
  EXPECT_EQ(gp_quote("a'b"), "'a''b'");
  EXPECT_EQ(gp_quote("x\ny"), "'x y'");
  EXPECT_EQ(file_slug("case 1/../x"), "case_1_.._x");
  EXPECT_EQ(file_slug("-x"), "case_-x");
  EXPECT_EQ(file_slug(""), "case_");
}

TEST(Geometry, M4KeepsExtremesAndIntervalsAreExact) {
  sim::Trace t(100000);
  for (std::size_t k = 0; k < t.size(); ++k) {
    t[k].t = 0.001 * static_cast<double>(k);
    t[k].w1 = 400.0;
  }
  t[54321].w1 = 900.0;  // a one-row spike
  t[77777].w1 = -5.0;
  const auto rows = m4_rows(t, {&sim::TraceRow::w1}, 500);
  EXPECT_LT(rows.size(), 2500u);
  EXPECT_TRUE(std::binary_search(rows.begin(), rows.end(), 54321u));
  EXPECT_TRUE(std::binary_search(rows.begin(), rows.end(), 77777u));
  EXPECT_EQ(rows.front(), 0u);
  EXPECT_EQ(rows.back(), t.size() - 1);
  EXPECT_EQ(m4_rows(t, {&sim::TraceRow::w1}, 0).size(), t.size());

  const auto iv = intervals({0.0, 0.1, 0.2, 0.3, 0.4}, {0, 1, 1, -1, 1}, 0.1);
  ASSERT_EQ(iv.size(), 3u);
  EXPECT_DOUBLE_EQ(iv[0].t0, 0.1);
  EXPECT_DOUBLE_EQ(iv[0].t1, 0.3);
  EXPECT_EQ(iv[1].state, -1);
  EXPECT_DOUBLE_EQ(iv[2].t1, 0.5);

  const sim::Scenario& sc = test::short_scenario();
  const Box3 vb = view_box(sc, test::short_runs());
  for (const Vec3& p : {sc.start_W, sc.goal_W})
    EXPECT_TRUE((p.array() > vb.lo.array()).all() && (p.array() < vb.hi.array()).all());
  for (const auto& o : sc.obstacles) {
    const Mesh m = mesh(o, vb);
    EXPECT_GT(m.triangles.size(), 10u);
    for (const auto& tri : m.triangles)
      for (int i : tri) EXPECT_LT(static_cast<std::size_t>(i), m.vertices.size());
    EXPECT_FALSE(wireframe(o, vb).empty());
    EXPECT_FALSE(footprint(o, vb).empty());
  }
}

TEST(Html, HelpersEscapeAndEncode) {
  EXPECT_EQ(html_escape("<a href=\"x\">&'</a>"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;");
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("M"), "TQ==");
  EXPECT_EQ(base64("Ma"), "TWE=");
  EXPECT_EQ(base64("Man"), "TWFu");
  const std::string t = markdown_to_html("## Table I: x\n\n| a | b |\n|---|---:|\n| 1 | <2> |\n\nSettings: s.\n");
  EXPECT_NE(t.find("<h3>Table I: x</h3>"), std::string::npos);
  EXPECT_NE(t.find("<th>a</th><th class=\"num\">b</th>"), std::string::npos);
  EXPECT_NE(t.find("<td class=\"num\">&lt;2&gt;</td>"), std::string::npos);
  EXPECT_NE(t.find("<p class=\"note\">Settings: s.</p>"), std::string::npos);
}

/// Writes the outputs `awquad paper` writes (commands.cpp), so `awquad report DIR` can read them.
void write_run_outputs(const std::string& dir, bool csv_traces, bool mat) {
  const auto& sc = test::short_scenario();
  const auto& runs = test::short_runs();
  for (const auto& r : runs) {
    if (!csv_traces) break;
    io::make_directories(dir + "/" + r.case_spec.name);
    io::write_file_atomic(dir + "/" + r.case_spec.name + "/trace.csv", io::trace_csv(r.trace, 5));
  }
  io::write_file_atomic(dir + "/scenario.toml", io::write_scenario(sc));
  io::write_file_atomic(dir + "/table.md", io::table_markdown(sc, runs));
  io::write_file_atomic(dir + "/table.csv", io::table_csv(runs));
  io::write_file_atomic(dir + "/summary.json", io::summary_json(sc, runs));
  if (mat) io::write_results_mat(dir + "/results.mat", sc, runs, 5);
}

TEST(Html, ReportFromADirectoryIsSelfContained) {
  if (!plotly_present())
    GTEST_SKIP() << "plotly.min.js not found at " << plotly_js_path(ReportOptions{})
                 << ": run ./scripts/install-deps.sh (npm ci in third_party/)";
  for (bool csv : {true, false}) {
    SCOPED_TRACE(csv ? "traces from trace.csv" : "traces from results.mat");
    const std::string dir = test::fresh_dir(csv ? "from_dir_csv" : "from_dir_mat");
    write_run_outputs(dir, csv, !csv);
    ReportOptions opt;
    opt.formats = {FigureFormat::Svg};
    const ReportResult res = write_report_from_dir(dir, opt, false);
    EXPECT_TRUE(res.html_written);
    for (const auto& w : res.warnings) ADD_FAILURE() << w;
    const std::string html = read_file(dir + "/report.html");
    EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
    EXPECT_NE(html.find("<table class=\"tableI\">"), std::string::npos);
    EXPECT_NE(html.find("case3_saturation_awc"), std::string::npos);
    EXPECT_NE(html.find("11.1839"), std::string::npos);  // the paper's value beside ours
    EXPECT_NE(html.find("plotly.js v"), std::string::npos);
    EXPECT_NE(html.find("id=\"plot3d\""), std::string::npos);
    EXPECT_NE(html.find("\"obstacles\":[{\"label\":\"cylinder"), std::string::npos);
    // One palette: case i has the colour of plot::case_colour(i) in the page and in the figures.
    const std::string fig2_gp = dir + "/figures/fig2_trajectories_3d.gp";
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string c = plot::case_colour(i);
      EXPECT_NE(html.find("\"colour\":\"" + c + "\""), std::string::npos) << c;
      if (fs::exists(fig2_gp)) {
        EXPECT_NE(read_file(fig2_gp).find(c), std::string::npos) << c;
      }
    }
    for (const char* c : plot::kRotorColours) EXPECT_NE(html.find(c), std::string::npos) << c;
    // Offline: nothing is fetched (no external scripts, styles, images or frames). plotly.js
    // itself holds link texts of features the page does not use (maps); leave it out.
    const auto lib = html.find("<script>\n/**\n* plotly.js v");
    ASSERT_NE(lib, std::string::npos);
    const std::string page = html.substr(0, lib) + html.substr(html.find("</script>", lib));
    EXPECT_EQ(page.find("<script src"), std::string::npos);
    EXPECT_EQ(page.find("<link"), std::string::npos);
    for (const char* attr : {"src=\"", "href=\"", "url(", "url(\"", "url('"})
      for (const char* scheme : {"http:", "https:", "//"})
        EXPECT_EQ(page.find(std::string(attr) + scheme), std::string::npos) << attr << scheme;
    EXPECT_EQ(page.find("<iframe"), std::string::npos);
    EXPECT_EQ(page.find("@import"), std::string::npos);
    EXPECT_EQ(count(html, "</script>"), count(html, "<script"));
    if (gnuplot_present()) {
      EXPECT_NE(html.find("data:image/svg+xml;base64,"), std::string::npos);
      EXPECT_TRUE(fs::exists(dir + "/figures/fig2_trajectories_3d.svg"));
    }
  }
}

TEST(Html, ReportFromDirRejectsAnEmptyDirectoryAndMissingPlotly) {
  const std::string dir = test::fresh_dir("from_empty");
  EXPECT_THROW(write_report_from_dir(dir, ReportOptions{}, false), InputError);
  EXPECT_THROW(write_report_from_dir(dir + "/absent", ReportOptions{}, false), InputError);
  write_run_outputs(dir, true, false);
  ReportOptions opt;
  opt.plotly_js = dir + "/no-plotly.min.js";
  opt.gnuplot = dir + "/no-gnuplot";
  try {
    write_report_from_dir(dir, opt, false);
    ADD_FAILURE() << "expected io::OutputError";
  } catch (const io::OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("install-deps.sh"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace awquad::report

// ---- The figure style: figures fit for a paper ------------------------------------------------

namespace awquad::report {
namespace {


namespace style {

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::string l;
  for (char c : s) {
    if (c == '\n') {
      out.push_back(l);
      l.clear();
    } else {
      l += c;
    }
  }
  if (!l.empty()) out.push_back(l);
  return out;
}

std::string trimmed(const std::string& s) {
  const auto a = s.find_first_not_of(' ');
  return a == std::string::npos ? std::string() : s.substr(a);
}

/// The scripts of the short run with case and scenario names that carry a marker and the
/// characters enhanced text would read as markup (gnuplot is not run: "true" stands in).
std::map<std::string, std::string> marked_scripts(const std::string& dir) {
  static sim::Scenario sc = test::short_scenario();
  sc.name = "scnZQX_x^2";
  static std::vector<sim::RunResult> runs = test::short_runs();
  for (std::size_t i = 0; i < runs.size(); ++i)
    runs[i].case_spec.name = "caseZQX_" + std::to_string(i) + "_a^b{c}@d";
  const std::string truth = find_executable("true");
  render_figures(dir, truth, sc, runs, ReportOptions{});
  std::map<std::string, std::string> gp;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".gp") gp[e.path().filename().string()] = read_file(e.path().string());
  return gp;
}

}  // namespace style

TEST(FigureStyle, EveryScriptSetsTheCommonStyleAndTerminals) {
  const auto gp = style::marked_scripts(test::fresh_dir("style_common"));
  ASSERT_GE(gp.size(), 8u);
  const std::string common = plot::gnuplot_style({3.5, 2.6}, "png svg pdf");
  // The style lines after the size line are the same in every script.
  const std::string tail = common.substr(common.find("fontname ="));
  for (const auto& [name, s] : gp) {
    SCOPED_TRACE(name);
    EXPECT_NE(s.find(tail), std::string::npos) << "the common style is not in the script";
    EXPECT_NE(s.find("width_in = 3.5;"), std::string::npos) << "not one column wide";
    EXPECT_NE(s.find(plot::gnuplot_terminals("  ")), std::string::npos);
    EXPECT_NE(s.find("fontname = 'Times'; fontsize = 8"), std::string::npos);
    EXPECT_EQ(s.find("(paper Fig."), std::string::npos) << "figure numbers belong in the caption";
    EXPECT_EQ(s.find("set title"), s.find("set title panel") ) << "no figure titles (captions say it)";
  }
}

TEST(FigureStyle, MultiPanelFiguresShareTheirLeftAndRightMargins) {
  const auto gp = style::marked_scripts(test::fresh_dir("style_panels"));
  for (const char* name : {"fig6_velocities.gp", "fig7_euler.gp", "saturation_timeline.gp",
                           "regime_timeline.gp"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(gp.count(name));
    const std::string& s = gp.at(name);
    // One multiplot layout with fixed margins: every panel gets the same left and right edge.
    EXPECT_EQ(count(s, "set multiplot layout"), 1u);
    EXPECT_NE(s.find("margins "), std::string::npos);
    EXPECT_EQ(s.find("set lmargin"), std::string::npos) << "a panel's own margin would misalign it";
  }
}

TEST(FigureStyle, UserTextOnlyInTheQuotedNamesBlockAndPrintedNoenhanced) {
  const auto gp = style::marked_scripts(test::fresh_dir("style_names"));
  for (const auto& [name, s] : gp) {
    SCOPED_TRACE(name);
    for (const auto& line : style::lines_of(s)) {
      const std::string t = style::trimmed(line);
      // File names carry the names slugged ([A-Za-z0-9._-]); the raw text has "^b{c}@d".
      if (t.find("^b{c}@d") == std::string::npos && t.find("scnZQX") == std::string::npos) continue;
      EXPECT_NE(t[0], '#') << "user text in a comment: " << line;
      // Only as `var = '...'` in the names block.
      const auto eq = t.find(" = '");
      EXPECT_TRUE(eq != std::string::npos && safe_name(t.substr(0, eq)) && t.back() == '\'')
          << "user text outside the names block: " << line;
    }
    // Every use of a name variable is printed noenhanced.
    for (const auto& line : style::lines_of(s)) {
      for (const char* use : {"title case", "title panel"}) {
        for (auto p = line.find(use); p != std::string::npos; p = line.find(use, p + 1)) {
          const auto end = line.find_first_of(",\\", p);
          const std::string use_text = line.substr(p, end == std::string::npos ? std::string::npos : end - p);
          EXPECT_NE(use_text.find("noenhanced"), std::string::npos) << line;
        }
      }
    }
  }
  // The names print as display names ("Case 1: ..." for caseN_...; here no caseN prefix).
  EXPECT_NE(gp.at("fig2_trajectories_3d.gp").find("case0 = 'caseZQX 0 a^b{c}@d'"), std::string::npos);
}

TEST(FigureStyle, HorizontalKeysWithSeveralRowsFixTheirColumns) {
  // gnuplot ignores maxrows in a horizontal key and wraps it by its width (the rotor legend
  // came out in three ragged rows): a key meant to have rows must say how many columns.
  const auto gp = style::marked_scripts(test::fresh_dir("style_keys"));
  std::size_t seen = 0;
  for (const auto& [name, s] : gp)
    for (const auto& line : style::lines_of(s)) {
      if (line.find("set key") == std::string::npos || line.find(" horizontal") == std::string::npos ||
          line.find("maxrows") == std::string::npos)
        continue;
      ++seen;
      EXPECT_NE(line.find("maxcols "), std::string::npos) << name << ": " << line;
    }
  EXPECT_GE(seen, 2u);  // the rotor figures and the timelines
}

TEST(FigureStyle, GustIsShadedAndInTheLegend) {
  const auto gp = style::marked_scripts(test::fresh_dir("style_gust"));
  for (const char* name : {"fig6_velocities.gp", "fig7_euler.gp", "saturation_timeline.gp"}) {
    SCOPED_TRACE(name);
    EXPECT_NE(gp.at(name).find("set object 1 rect"), std::string::npos);
    EXPECT_NE(gp.at(name).find("title 'gust'"), std::string::npos);
  }
}

TEST(FigureStyle, TheViewBoxFitsThePathsVertically) {
  // A 20 m tall column beside the path: the box keeps the paths' altitude range (plus a small
  // margin), not the column's.
  sim::Scenario sc = test::short_scenario();
  world::Cylinder tall;
  tall.center_W = Vec3(1.0, 1.0, 0.0);
  tall.radius_m = 0.3;
  tall.height_m = 20.0;
  sc.obstacles = {tall};
  const auto& runs = test::short_runs();
  double zlo = 1e9, zhi = -1e9;
  for (const auto& r : runs)
    for (const auto& row : r.trace) zlo = std::min(zlo, row.z), zhi = std::max(zhi, row.z);
  zlo = std::min({zlo, sc.start_W.z(), sc.goal_W.z()});
  zhi = std::max({zhi, sc.start_W.z(), sc.goal_W.z()});
  const Box3 vb = view_box(sc, runs);
  EXPECT_GE(zlo - vb.lo.z(), 0.0);
  EXPECT_LE(zlo - vb.lo.z(), 0.6);
  EXPECT_LE(vb.hi.z() - zhi, 0.6);
  // Horizontally the column near the path is in the box.
  EXPECT_LE(vb.lo.x(), 0.7);
  EXPECT_FALSE(wireframe(tall, vb).empty());
}

// ---- playback -----------------------------------------------------------------------------------

TEST(Playback, SensedPointsLieOnTheObstaclesAndRotorsFollowTheGeometry) {
  const sim::Scenario sc = test::short_scenario();
  const auto& runs = test::short_runs();
  const PlaybackFrames pf = playback_frames(runs, sc, 0.04, 1500);
  ASSERT_EQ(pf.cases.size(), runs.size());
  const world::World w(sc.obstacles);
  std::size_t points = 0;
  for (const auto& c : pf.cases) {
    ASSERT_EQ(c.sensed_W.size(), c.p_W.size());
    for (std::size_t k = 0; k < c.p_W.size(); ++k)
      for (const Vec3& s : c.sensed_W[k]) {
        EXPECT_NEAR(w.signed_distance(s), 0.0, 1e-9) << "a sensed point off every surface";
        EXPECT_LE((s - c.p_W[k]).norm(), sc.sensor.range_max_m + 1e-9);
        ++points;
      }
  }
  EXPECT_GT(points, 0u) << "the short run never sees its obstacle";
  // Rotor offsets: the vehicle's own rotor positions turned by the attitude (a plus frame
  // differs from the X frame the playback once assumed).
  std::vector<model::Rotor> plus(4);
  const double l = 0.2;
  const Vec3 pos[4] = {{l, 0, 0}, {0, l, 0}, {-l, 0, 0}, {0, -l, 0}};
  for (int i = 0; i < 4; ++i) plus[i].position_B = pos[i];
  const auto r = rotor_offsets_W(Vec3(0.0, 0.0, 0.5 * 3.14159265358979323846), plus);
  EXPECT_NEAR(r[0].x(), 0.0, 1e-12);  // yaw 90 deg: front (x_B) points along y_W
  EXPECT_NEAR(r[0].y(), l, 1e-12);
  EXPECT_NEAR(r[1].x(), -l, 1e-12);
  EXPECT_NEAR(r[1].y(), 0.0, 1e-12);
}

// ---- --video ----------------------------------------------------------------------------------

TEST(Video, AShortRunGivesAnMp4WithOneFramePerFrameTime) {
  const std::string ffmpeg = find_executable("ffmpeg"), ffprobe = find_executable("ffprobe");
  if (ffmpeg.empty() || ffprobe.empty() || !gnuplot_present())
    GTEST_SKIP() << "ffmpeg, ffprobe or gnuplot missing: install them (sudo apt-get install ffmpeg "
                    "gnuplot-nox, or ./scripts/install-deps.sh) to run this test";
  const std::string dir = test::fresh_dir("video");
  VideoRequest vr;
  vr.work_dir = dir;
  vr.mp4_path = dir + "/flight.mp4";
  vr.gnuplot = find_gnuplot(ReportOptions{});
  vr.ffmpeg = ffmpeg;
  vr.width_px = 480;  // smaller frames: faster
  vr.height_px = 270;
  const auto& runs = test::short_runs();
  const VideoOutcome v = write_video(vr, test::short_scenario(), runs);
  ASSERT_TRUE(v.written) << v.message;
  // The 2 s flight at real time: a frame every 1/25 s from 0 to 2 s.
  const double t_end = runs[static_cast<std::size_t>(focus_case(runs))].trace.back().t;
  const int expected = static_cast<int>(std::floor(t_end * 25 + 1e-9)) + 1;
  EXPECT_EQ(v.frames, expected);
  EXPECT_DOUBLE_EQ(v.speedup, 1.0);
  EXPECT_FALSE(fs::exists(dir + "/.video-frames")) << "the scratch frames are removed";
  const int rc = run_processes({{ffprobe,
                                 {"-v", "error", "-count_frames", "-select_streams", "v:0",
                                  "-show_entries", "stream=codec_name,width,height,nb_read_frames,avg_frame_rate",
                                  "-show_entries", "format=duration", "-of", "default=nw=1", vr.mp4_path},
                                 dir,
                                 dir + "/ffprobe.txt"}},
                               1)[0];
  ASSERT_EQ(rc, 0) << read_file(dir + "/ffprobe.txt");
  std::map<std::string, std::string> kv;
  std::istringstream in(read_file(dir + "/ffprobe.txt"));
  for (std::string line; std::getline(in, line);)
    if (const auto eq = line.find('='); eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  EXPECT_EQ(kv["codec_name"], "h264");
  EXPECT_EQ(kv["width"], "480");
  EXPECT_EQ(kv["height"], "270");
  EXPECT_EQ(kv["avg_frame_rate"], "25/1");
  EXPECT_EQ(kv["nb_read_frames"], std::to_string(expected));
  EXPECT_NEAR(std::stod(kv["duration"].empty() ? "0" : kv["duration"]), expected / 25.0, 0.05);
}

TEST(Video, AMissingFfmpegIsNamedWithHowToInstallIt) {
  ReportOptions opt;
  opt.ffmpeg = "/no/such/ffmpeg";
  const std::string why = video_unavailable(opt);
  EXPECT_NE(why.find("ffmpeg"), std::string::npos);
  EXPECT_NE(why.find("apt-get install ffmpeg"), std::string::npos);
}

}  // namespace
}  // namespace awquad::report
