// GCC 12 with -fsanitize=address reports a false -Wmaybe-uninitialized inside std::function as
// std::regex instantiates it (the asan-ubsan preset builds with -Werror): off for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// The user documentation quotes values and outputs of the code: they must agree with it.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/world/wind.hpp"
#include "support/files.hpp"

namespace awquad::io {
namespace {

std::string source_file(const std::string& rel) {
  return test::read_text(std::string(AWQUAD_SOURCE_DIR) + "/" + rel);
}

std::string first_line_with(const std::string& text, const std::string& prefix) {
  const auto at = text.find("\n" + prefix);
  if (at == std::string::npos) return "";
  return text.substr(at + 1, text.find('\n', at + 1) - at - 1);
}

TEST(Docs, ScenarioMdStatesTheDefaultGust) {
  const std::string doc = source_file("docs/scenario.md");
  std::smatch m;
  const std::string row = first_line_with(doc, "| `magnitude` | float | N | ");
  ASSERT_TRUE(std::regex_search(row, m, std::regex("\\| N \\| `([0-9.eE+-]+)`"))) << row;
  EXPECT_EQ(std::stod(m[1].str()), world::RectangularGust{}.magnitude_N);
  EXPECT_EQ(std::stod(m[1].str()), paper_scenario().wind.magnitude_N);
}

TEST(Docs, ReadmeTableHasTheColumnsAwquadPaperPrints) {
  const sim::Scenario sc = paper_scenario();
  std::vector<sim::RunResult> runs(sc.cases.size());
  for (std::size_t i = 0; i < runs.size(); ++i) runs[i].case_spec = sc.cases[i];
  const std::string table = table_markdown(sc, runs);
  const std::string header = first_line_with(table, "| case |");
  ASSERT_FALSE(header.empty()) << table;
  EXPECT_EQ(first_line_with(source_file("README.md"), "| case |"), header);
}

}  // namespace
}  // namespace awquad::io
