#pragma once
// Shared helpers of the report tests: the short paper runs, files, and format checks.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "awquad/sim/closed_loop.hpp"

namespace awquad::report::test {

/// The paper scenario shortened to 2 s and its three cases, run once per test program.
const sim::Scenario& short_scenario();
const std::vector<sim::RunResult>& short_runs();
/// Every case of `sc`, run in parallel (one thread per case), in the scenario's order.
std::vector<sim::RunResult> run_all_cases(const sim::Scenario& sc);

/// A fresh, empty directory under the build tree (kept after the test for inspection).
std::string fresh_dir(const std::string& name);

std::string read_file(const std::string& path);

/// PNG checks: the signature, the IHDR size, and the number of distinct pixel colours (decoded
/// with zlib; 8-bit RGB/RGBA/grey, non-interlaced, as cairo writes them). Returns a failure
/// message or "".
struct PngInfo {
  unsigned width = 0, height = 0;
  std::size_t distinct_colours = 0;
};
std::string check_png(const std::string& bytes, PngInfo* info = nullptr);

}  // namespace awquad::report::test
