// The .mat export: a trace round-trips bit for bit through matio's own reader.
#include <gtest/gtest.h>
#include <matio.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "awquad/io/mat_file.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/math/error.hpp"
#include "test_support.hpp"

namespace awquad::io {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::string mat_string(matvar_t* v) {
  if (!v || v->class_type != MAT_C_CHAR) return "<not a char array>";
  const std::size_t n = v->dims[0] * v->dims[1];
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    if (v->data_size == 1) s += static_cast<const char*>(v->data)[i];
    else if (v->data_size == 2) s += static_cast<char>(static_cast<const std::uint16_t*>(v->data)[i]);
  }
  return s;
}

double mat_scalar(matvar_t* v) {
  if (!v || v->class_type != MAT_C_DOUBLE || v->dims[0] * v->dims[1] != 1) return -12345.0;
  return *static_cast<const double*>(v->data);
}

TEST(MatFile, TraceRoundTripsExactlyThroughMatio) {
  const auto& sc = report::test::short_scenario();
  auto runs = report::test::short_runs();
  // Values that text formats get wrong: subnormals, signed zero, non-finite.
  runs[0].trace[1].x = std::numeric_limits<double>::denorm_min();
  runs[0].trace[2].y = -0.0;
  runs[0].trace[3].fx_ext = std::numeric_limits<double>::infinity();
  runs[0].trace[4].n_e = std::numeric_limits<double>::quiet_NaN();
  runs[0].trace[5].t = 0.1 + 0.2;
  const std::string dir = report::test::fresh_dir("mat");
  const std::string path = dir + "/results.mat";
  write_results_mat(path, sc, runs);
  const auto vars = mat_variable_names(runs);
  ASSERT_EQ(vars.size(), 3u);
  EXPECT_EQ(vars[0], "case1_no_saturation");

  mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  ASSERT_NE(mat, nullptr);
  EXPECT_EQ(Mat_GetVersion(mat), MAT_FT_MAT5);
  const auto& cols = sim::trace_columns();
  for (std::size_t c = 0; c < runs.size(); ++c) {
    SCOPED_TRACE(vars[c]);
    matvar_t* st = Mat_VarRead(mat, vars[c].c_str());
    ASSERT_NE(st, nullptr);
    ASSERT_EQ(st->class_type, MAT_C_STRUCT);
    EXPECT_EQ(Mat_VarGetNumberOfFields(st), cols.size());
    const auto& tr = runs[c].trace;
    for (const auto& col : cols) {
      matvar_t* f = Mat_VarGetStructFieldByName(st, col.name, 0);
      ASSERT_NE(f, nullptr) << col.name;
      ASSERT_EQ(f->class_type, MAT_C_DOUBLE) << col.name;
      ASSERT_EQ(f->rank, 2);
      ASSERT_EQ(f->dims[0], tr.size()) << col.name;  // a column vector
      ASSERT_EQ(f->dims[1], 1u) << col.name;
      const double* d = static_cast<const double*>(f->data);
      std::size_t bad = 0;
      for (std::size_t k = 0; k < tr.size(); ++k) bad += !same_bits(d[k], tr[k].*(col.member));
      EXPECT_EQ(bad, 0u) << col.name;
    }
    Mat_VarFree(st);
  }

  matvar_t* s = Mat_VarRead(mat, "summary");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(mat_string(Mat_VarGetStructFieldByName(s, "scenario", 0)), "paper");
  matvar_t* settings = Mat_VarGetStructFieldByName(s, "settings", 0);
  ASSERT_NE(settings, nullptr);
  EXPECT_EQ(mat_scalar(Mat_VarGetStructFieldByName(settings, "duration", 0)), 2.0);
  EXPECT_EQ(mat_scalar(Mat_VarGetStructFieldByName(settings, "rotor_speed_max", 0)), 628.0);
  matvar_t* units = Mat_VarGetStructFieldByName(s, "units", 0);
  EXPECT_EQ(mat_string(Mat_VarGetStructFieldByName(units, "w1", 0)), "rad/s");
  matvar_t* cases = Mat_VarGetStructFieldByName(s, "cases", 0);
  ASSERT_NE(cases, nullptr);
  ASSERT_EQ(cases->dims[0] * cases->dims[1], 3u);
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_EQ(mat_string(Mat_VarGetStructFieldByName(cases, "name", c)), runs[c].case_spec.name);
    EXPECT_EQ(mat_string(Mat_VarGetStructFieldByName(cases, "variable", c)), vars[c]);
    EXPECT_TRUE(same_bits(mat_scalar(Mat_VarGetStructFieldByName(cases, "distance_m", c)),
                          runs[c].metrics.distance_m));
    EXPECT_EQ(mat_scalar(Mat_VarGetStructFieldByName(cases, "paper_distance_m", c)),
              *runs[c].case_spec.paper_distance_m);
    EXPECT_EQ(mat_string(Mat_VarGetStructFieldByName(cases, "outcome", c)),
              sim::to_string(runs[c].metrics.outcome));
  }
  // arrival within 2 s does not happen: an absent value is NaN.
  EXPECT_TRUE(std::isnan(mat_scalar(Mat_VarGetStructFieldByName(cases, "arrival_time_s", 0))));
  Mat_VarFree(s);
  Mat_Close(mat);

  // awquad's own reader gives the same rows back.
  const sim::Trace back = read_mat_trace(path, vars[0]);
  ASSERT_EQ(back.size(), runs[0].trace.size());
  for (std::size_t k = 0; k < back.size(); ++k)
    for (const auto& col : cols)
      ASSERT_TRUE(same_bits(back[k].*(col.member), runs[0].trace[k].*(col.member))) << k << " " << col.name;
  const auto index = read_mat_case_index(path);
  ASSERT_EQ(index.size(), 3u);
  EXPECT_EQ(index[2].name, "case3_saturation_awc");
  EXPECT_EQ(mat_variables(path).back(), "summary");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(MatFile, ThinningMatchesTraceCsv) {
  const auto& sc = report::test::short_scenario();
  const auto& runs = report::test::short_runs();
  const std::string path = report::test::fresh_dir("mat_thin") + "/r.mat";
  write_results_mat(path, sc, runs, 7);
  const sim::Trace fromcsv = parse_trace_csv(trace_csv(runs[1].trace, 7));
  const sim::Trace frommat = read_mat_trace(path, mat_variable_names(runs)[1]);
  ASSERT_EQ(frommat.size(), fromcsv.size());
  for (std::size_t k = 0; k < frommat.size(); ++k) {
    EXPECT_EQ(frommat[k].t, fromcsv[k].t);
    EXPECT_EQ(frommat[k].w3_cmd, fromcsv[k].w3_cmd);
  }
}

TEST(MatFile, VariableNamesAreValidAndUnique) {
  std::vector<sim::RunResult> runs(5);
  runs[0].case_spec.name = "1st case";
  runs[1].case_spec.name = "summary";
  runs[2].case_spec.name = "a-b";
  runs[3].case_spec.name = "a_b";
  runs[4].case_spec.name = std::string(80, 'x');
  const auto v = mat_variable_names(runs);
  EXPECT_EQ(v[0], "case_1st_case");
  EXPECT_EQ(v[1], "summary_2");
  EXPECT_EQ(v[2], "a_b");
  EXPECT_EQ(v[3], "a_b_2");
  EXPECT_EQ(v[4].size(), 63u);
}

TEST(MatFile, ReadingErrorsAreInputErrors) {
  const std::string dir = report::test::fresh_dir("mat_errors");
  EXPECT_THROW(read_mat_trace(dir + "/absent.mat", "x"), InputError);
  write_results_mat(dir + "/r.mat", report::test::short_scenario(), report::test::short_runs());
  EXPECT_THROW(read_mat_trace(dir + "/r.mat", "no_such_case"), InputError);
  EXPECT_THROW(write_results_mat(dir + "/no/such/dir/r.mat", report::test::short_scenario(),
                                 report::test::short_runs()),
               OutputError);
}

}  // namespace
}  // namespace awquad::io
