// Only results that give the paper's Table I distances are shown beside them: a scenario of
// one's own (no [[cases]], or cases without paper_distance) is titled with its name and has
// no paper column, in table.md and in report.html.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/report/html.hpp"

namespace awquad::report {
namespace {

// Results with default metrics, one per case of sc (the tables only read the case and metrics).
std::vector<sim::RunResult> fake_runs(const sim::Scenario& sc) {
  std::vector<sim::RunResult> runs(sc.cases.size());
  for (std::size_t i = 0; i < runs.size(); ++i) runs[i].case_spec = sc.cases[i];
  return runs;
}

bool has(const std::string& text, const std::string& fragment) {
  return text.find(fragment) != std::string::npos;
}

std::string html_of(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs) {
  HtmlInput in;
  in.scenario = &sc;
  in.runs = &runs;
  in.table_md = io::table_markdown(sc, runs);
  return build_html(in);
}

TEST(PaperColumn, AScenarioWithoutCasesIsNotComparedWithThePaper) {
  const sim::Scenario sc = io::read_scenario("[scenario]\nname = \"mine\"\n", "mine.toml");
  ASSERT_EQ(sc.cases.size(), 3u);  // the paper's three combinations
  for (const auto& c : sc.cases) EXPECT_FALSE(c.paper_distance_m) << c.name;
  const auto runs = fake_runs(sc);
  EXPECT_FALSE(io::compares_with_paper(runs));
  const std::string md = io::table_markdown(sc, runs);
  EXPECT_EQ(md.rfind("## mine: distance travelled\n", 0), 0u) << md;
  EXPECT_FALSE(has(md, "Table I")) << md;
  EXPECT_FALSE(has(md, "paper [m]")) << md;
  EXPECT_FALSE(has(md, "6.4576")) << md;
  const std::string html = html_of(sc, runs);
  EXPECT_FALSE(has(html, "beside the paper"));
  EXPECT_FALSE(has(html, ">Table I<"));
}

TEST(PaperColumn, ThePaperScenarioAndExplicitDistancesAre) {
  const sim::Scenario paper = io::paper_scenario();
  const auto runs = fake_runs(paper);
  const std::string md = io::table_markdown(paper, runs);
  EXPECT_EQ(md.rfind("## Table I: distance travelled (paper)\n", 0), 0u) << md;
  EXPECT_TRUE(has(md, "| paper [m] |")) << md;
  EXPECT_TRUE(has(md, "| 15.0744 |")) << md;
  EXPECT_TRUE(has(html_of(paper, runs), "beside the paper"));

  const sim::Scenario own = io::read_scenario(
      "[scenario]\nname = \"mine\"\n[[cases]]\nname = \"a\"\npaper_distance = 7.5\n[[cases]]\n"
      "name = \"b\"\n",
      "mine.toml");
  const std::string md2 = io::table_markdown(own, fake_runs(own));
  EXPECT_TRUE(has(md2, "| paper [m] |")) << md2;
  EXPECT_TRUE(has(md2, "| 7.5000 |")) << md2;
  EXPECT_TRUE(has(md2, "| none |")) << md2;
}

// The paper's cases flown by another controller (a registered one, a user's, a Python one):
// not "Table I", no paper column or bars, the Remark 1/2 figures (the paper controller's) are
// "-", and AWC is what that controller applied, not what the case asks.
TEST(PaperColumn, AnotherControllerOnThePaperCasesIsNotComparedWithThePaper) {
  const sim::Scenario paper = io::paper_scenario();
  auto runs = fake_runs(paper);
  for (auto& r : runs) {
    r.metrics.paper_controller = false;
    r.metrics.antiwindup = control::AntiWindup::None;  // e.g. cascaded_pid: no AWC loop
  }
  EXPECT_FALSE(io::compares_with_paper(runs));
  const std::string md = io::table_markdown(paper, runs);
  EXPECT_EQ(md.rfind("## paper: distance travelled\n", 0), 0u) << md;
  EXPECT_FALSE(has(md, "Table I")) << md;
  EXPECT_FALSE(has(md, "paper [m]")) << md;
  EXPECT_FALSE(has(md, "15.0744")) << md;
  EXPECT_TRUE(has(md, "| case3_saturation_awc | yes | clip | no | ")) << md;
  EXPECT_TRUE(has(md, " | - | - |\n")) << md;
  const std::string csv = io::table_csv(runs);
  EXPECT_FALSE(has(csv, "15.0744")) << csv;
  EXPECT_TRUE(has(csv, "case3_saturation_awc,1,0,")) << csv;
  const std::string html = html_of(paper, runs);
  EXPECT_FALSE(has(html, "beside the paper"));
  EXPECT_FALSE(has(html, "15.0744"));
  const std::string json = io::summary_json(paper, runs);
  EXPECT_FALSE(has(json, "15.0744")) << json;

  runs[2].metrics.antiwindup = control::AntiWindup::StaticAwc;  // e.g. "cascaded" in case 3
  EXPECT_TRUE(has(io::table_markdown(paper, runs), "| case3_saturation_awc | yes | clip | yes | "));
  EXPECT_TRUE(has(io::table_csv(runs), "case3_saturation_awc,1,1,"));
}

}  // namespace
}  // namespace awquad::report
