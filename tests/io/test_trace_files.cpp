// Trace files written in chunks: the CSV writer gives the bytes of the reference format (fmt "{}"
// per number), whatever the selection, thinning and block size.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "awquad/io/outputs.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/io/trace_files.hpp"
#include "awquad/math/error.hpp"

namespace {

using namespace awquad;

// The trace.csv format as specified (docs/trace.md): fmt's runtime "{}" for every number.
std::string reference_csv(const sim::Trace& trace, const std::vector<std::size_t>& cols, int every) {
  const auto& all = sim::trace_columns();
  std::string s;
  for (std::size_t c = 0; c < cols.size(); ++c) s += (c ? "," : "") + std::string(all[cols[c]].name);
  s += '\n';
  for (std::size_t k = 0; k < trace.size(); ++k) {
    if (k % static_cast<std::size_t>(every) != 0 && k + 1 != trace.size()) continue;
    for (std::size_t c = 0; c < cols.size(); ++c)
      s += fmt::format("{}{}", c ? "," : "", trace[k].*(all[cols[c]].member));
    s += '\n';
  }
  return s;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<double> awkward_doubles() {
  std::vector<double> v = {0.0, -0.0, 1.0, -1.0, 0.1, 1e-5, 1e-4, 0.0001234, 1e15, 1e16, 1e17,
                           123456789012345678.0, 9007199254740993.0, 5e-324, 2.2250738585072014e-308,
                           std::numeric_limits<double>::max(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN(), 0.009000000000000001, 628.0, 1.4e-07};
  std::mt19937_64 g(7);
  for (int i = 0; i < 200000; ++i) {
    const std::uint64_t b = g();
    double x;
    if (i % 2 == 0) {
      std::memcpy(&x, &b, sizeof x);  // any bit pattern
    } else {
      x = std::ldexp(static_cast<double>(b >> 11), -53) * std::pow(10.0, static_cast<int>(b % 41) - 20);
    }
    v.push_back(x);
  }
  return v;
}

TEST(AppendDouble, SameBytesAsFmtForAnyDouble) {
  char buf[io::kMaxDoubleChars];
  for (const double x : awkward_doubles()) {
    const std::string want = fmt::format("{}", x);
    char* end = io::append_double(buf, x);
    ASSERT_LE(static_cast<std::size_t>(end - buf), io::kMaxDoubleChars);
    ASSERT_EQ(std::string(static_cast<char*>(buf), end), want);
  }
}

sim::Trace synthetic_trace(std::size_t rows) {
  const auto v = awkward_doubles();
  const auto& cols = sim::trace_columns();
  sim::Trace t(rows);
  std::size_t i = 0;
  for (auto& r : t)
    for (const auto& c : cols) r.*(c.member) = v[i++ % v.size()];
  return t;
}

TEST(CsvTraceWriter, SameBytesAsTheReferenceForAnySelectionAndThinning) {
  const std::string dir = (std::filesystem::temp_directory_path() / "awquad_trace_files").string();
  std::filesystem::create_directories(dir);
  const sim::Trace trace = synthetic_trace(3001);
  const std::vector<std::vector<std::size_t>> selections = {io::all_trace_columns(), {0}, {0, 3, 17, 88}};
  for (const auto& cols : selections)
    for (const int every : {1, 7, 3001, 5000}) {
      const std::string path = dir + "/trace.csv";
      io::CsvTraceWriter w(path, cols);
      io::write_trace(trace, {&w}, every);
      w.close("", "");
      EXPECT_EQ(slurp(path), reference_csv(trace, cols, every)) << cols.size() << " columns, every " << every;
    }
  EXPECT_EQ(io::trace_csv(trace, 7), reference_csv(trace, io::all_trace_columns(), 7));
  std::filesystem::remove_all(dir);
}

TEST(TraceThinner, BlocksOfAnySizeGiveTheSameRows) {
  const sim::Trace trace = synthetic_trace(50);
  struct Collect final : io::TraceSink {
    std::vector<std::size_t> cols{0, 1};
    std::vector<double> got;
    const std::vector<std::size_t>& columns() const override { return cols; }
    void write_rows(const double* r, std::size_t n) override { got.insert(got.end(), r, r + 2 * n); }
    void close(const std::string&, const std::string&) override {}
  };
  Collect a, b;
  io::TraceThinner ta({&a}, 4, 1), tb({&b}, 4, 1000);
  for (const auto& r : trace) {
    ta.add(r);
    tb.add(r);
  }
  ta.finish();
  tb.finish();
  ASSERT_EQ(a.got.size(), 2u * 14u);  // rows 0, 4, ..., 48 and the last row 49
  EXPECT_EQ(std::memcmp(a.got.data(), b.got.data(), a.got.size() * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&a.got[26], &trace[49].t, sizeof(double)), 0);
}

TEST(TraceFormat, ParsesTheThreeNames) {
  EXPECT_EQ(io::parse_trace_format("csv"), io::TraceFormat::Csv);
  EXPECT_EQ(io::parse_trace_format("hdf5"), io::TraceFormat::Hdf5);
  EXPECT_EQ(io::parse_trace_format("both"), io::TraceFormat::Both);
  EXPECT_THROW(io::parse_trace_format("parquet"), awquad::InputError);
}

}  // namespace

namespace {

// A trace streamed from the run (RunOptions::on_row through a TraceThinner, no trace held)
// equals the in-memory trace written afterwards, bit for bit.
TEST(TraceStream, RowsStreamedFromTheRunEqualTheInMemoryTraceWritten) {
  const sim::Scenario sc = io::paper_scenario({{"simulation.duration", "1.5"}});
  const std::string dir = (std::filesystem::temp_directory_path() / "awquad_trace_stream").string();
  std::filesystem::create_directories(dir);
  for (const std::size_t ci : {std::size_t{0}, std::size_t{2}}) {
    const sim::RunResult r = sim::run_case(sc, sc.cases[ci]);
    for (const int every : {1, 7}) {
      io::CsvTraceWriter w(dir + "/trace.csv", io::all_trace_columns());
      io::TraceThinner thin({&w}, every);
      sim::RunOptions opt;
      opt.record_trace = false;
      opt.on_row = [&](const sim::TraceRow& row) { thin.add(row); };
      const sim::RunResult streamed = sim::run_case(sc, sc.cases[ci], opt);
      thin.finish();
      w.close("", "");
      EXPECT_TRUE(streamed.trace.empty());
      EXPECT_EQ(slurp(dir + "/trace.csv"), reference_csv(r.trace, io::all_trace_columns(), every));
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
