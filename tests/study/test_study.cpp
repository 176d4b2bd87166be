// Sweeps: parameter parsing, the sample plan, determinism over threads and shards, merging,
// and input errors caught before any run. Runs are short (simulation.duration well under 1 s);
// nothing here is timed.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "awquad/math/error.hpp"
#include "awquad/study/bench.hpp"
#include "awquad/study/merge.hpp"
#include "awquad/study/outputs.hpp"
#include "awquad/study/param.hpp"
#include "awquad/study/progress.hpp"
#include "awquad/study/sweep.hpp"
#include "awquad/study/table.hpp"
#include "awquad/study/row_journal.hpp"
#include "support/files.hpp"

using namespace awquad;
using namespace awquad::study;
namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) { return awquad::test::read_text(p); }

fs::path temp_dir(const std::string& name) { return awquad::test::fresh_temp_path("test_study", name); }

double num(const Value& v) {
  if (const double* d = std::get_if<double>(&v)) return *d;
  return static_cast<double>(std::get<std::int64_t>(v));
}

/// Expects InputError whose message contains every fragment.
template <class F>
void expect_input_error(F f, std::initializer_list<const char*> fragments) {
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    for (const char* frag : fragments)
      EXPECT_NE(std::string(e.what()).find(frag), std::string::npos)
          << "message: " << e.what() << "\nmissing: " << frag;
  }
}

/// Rewrites the results_hash of a shard's sweep.toml to match its (edited) results.csv, as an
/// editor who knows the format would.
void rehash(const fs::path& dir) {
  std::string toml = read(dir / "sweep.toml");
  const auto at = toml.find("results_hash = \"");
  ASSERT_NE(at, std::string::npos) << toml;
  const auto start = at + 16;
  toml.replace(start, toml.find('"', start) - start, shard_results_hash(read(dir / "results.csv")));
  std::ofstream(dir / "sweep.toml", std::ios::binary) << toml;
}

StudyDefinition short_def(std::vector<std::string> params, double duration = 0.3) {
  StudyDefinition d;
  d.name = "test";
  d.sets = {"simulation.duration=" + std::to_string(duration)};
  d.params = std::move(params);
  return d;
}

}  // namespace

// ---- parameters ----

TEST(Param, RangeValuesAreRoundedToTheDecimalsWritten) {
  const ParamSpec p = parse_param("wind.magnitude=0:0.1:0.3");
  EXPECT_EQ(p.key, "wind.magnitude");
  ASSERT_EQ(p.values.size(), 4u);
  EXPECT_EQ(std::get<double>(p.values[1]), 0.1);
  EXPECT_EQ(std::get<double>(p.values[3]), 0.3);  // not 0.30000000000000004
  EXPECT_EQ(parse_param("a=0:0.25:1").values.size(), 5u);
  EXPECT_EQ(parse_param("a=0:0.3:1").values.size(), 4u);  // 0, 0.3, 0.6, 0.9: STOP not on the grid
  EXPECT_EQ(parse_param("a=1:1:1").values.size(), 1u);
  // STOP - START overflows a double here; the range still has exactly three finite values.
  const ParamSpec wide = parse_param("a=-1e308:1e308:1e308");
  ASSERT_EQ(wide.values.size(), 3u);
  EXPECT_EQ(std::get<double>(wide.values[0]), -1e308);
  EXPECT_EQ(std::get<double>(wide.values[1]), 0.0);
  EXPECT_EQ(std::get<double>(wide.values[2]), 1e308);
  const ParamSpec down = parse_param("a=1.5e308:-1e308:-1.5e308");
  ASSERT_EQ(down.values.size(), 4u);
  EXPECT_EQ(std::get<double>(down.values[3]), -1.5e308);
}

TEST(Param, IntegerRangesDescendingRangesListsAndUniform) {
  const ParamSpec i = parse_param("controller.reference_order=3:1:5");
  ASSERT_EQ(i.values.size(), 3u);
  EXPECT_EQ(std::get<std::int64_t>(i.values[2]), 5);
  const ParamSpec d = parse_param("x=1:-0.5:0");
  ASSERT_EQ(d.values.size(), 3u);
  EXPECT_EQ(std::get<double>(d.values[2]), 0.0);
  const ParamSpec l = parse_param("controller.awc_loop={exact, one_sample_delay}");
  EXPECT_EQ(l.kind, ParamSpec::Kind::List);
  ASSERT_EQ(l.values.size(), 2u);
  EXPECT_EQ(std::get<std::string>(l.values[1]), "one_sample_delay");
  const ParamSpec m = parse_param("x={1, 2.5, true, \"a,b\"}");
  ASSERT_EQ(m.values.size(), 4u);
  EXPECT_EQ(std::get<std::int64_t>(m.values[0]), 1);
  EXPECT_EQ(std::get<double>(m.values[1]), 2.5);
  EXPECT_EQ(std::get<bool>(m.values[2]), true);
  EXPECT_EQ(std::get<std::string>(m.values[3]), "a,b");
  const ParamSpec u = parse_param("wind.azimuth_deg=uniform(0, 360)");
  EXPECT_EQ(u.kind, ParamSpec::Kind::Uniform);
  EXPECT_EQ(u.lo, 0.0);
  EXPECT_EQ(u.hi, 360.0);
}

TEST(Param, BadRangesAreRejectedWithTheReason) {
  expect_input_error([] { parse_param("wind.magnitude=0:0:3"); }, {"wind.magnitude=0:0:3", "STEP is 0"});
  expect_input_error([] { parse_param("wind.magnitude=3:1:0"); }, {"START 3 > STOP 0", "positive STEP"});
  expect_input_error([] { parse_param("wind.magnitude=0:-1:3"); }, {"negative STEP"});
  expect_input_error([] { parse_param("wind.magnitude=0:1"); }, {"malformed", "START:STEP:STOP"});
  expect_input_error([] { parse_param("wind.magnitude=0:1:2:3"); }, {"malformed"});
  expect_input_error([] { parse_param("wind.magnitude=0:x:3"); }, {"STEP \"x\" is not a finite number"});
  expect_input_error([] { parse_param("wind.magnitude=0:1:inf"); }, {"STOP"});
  expect_input_error([] { parse_param("wind.magnitude=2"); }, {"use --set for a single value"});
  expect_input_error([] { parse_param("wind.magnitude"); }, {"no '='"});
  expect_input_error([] { parse_param("=0:1:2"); }, {"the key is empty"});
  expect_input_error([] { parse_param("wind..magnitude=0:1:2"); }, {"key name is missing"});
  expect_input_error([] { parse_param("gains.K_a[x]=0:1:2"); }, {"malformed index"});
  expect_input_error([] { parse_param("x={}"); }, {"the list is empty"});
  expect_input_error([] { parse_param("x={1,,2}"); }, {"empty element"});
  expect_input_error([] { parse_param("x=uniform(2,1)"); }, {"expected A < B"});
  expect_input_error([] { parse_param("x=uniform(1)"); }, {"two numbers"});
  expect_input_error([] { parse_param("x=0:1e-9:1"); }, {"more than"});
}

TEST(Param, KeyPaths) {
  const auto s = parse_key_path("obstacles[0].radius");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].name, "obstacles");
  EXPECT_TRUE(s[1].is_index());
  EXPECT_EQ(s[1].index, 0u);
  EXPECT_EQ(s[2].name, "radius");
}

TEST(Param, TomlLiteralsRoundTrip) {
  EXPECT_EQ(toml_literal(Value(1.0)), "1.0");
  EXPECT_EQ(toml_literal(Value(0.1)), "0.1");
  EXPECT_EQ(toml_literal(Value(1e-20)), "1e-20");
  EXPECT_EQ(toml_literal(Value(std::int64_t{3})), "3");
  EXPECT_EQ(toml_literal(Value(std::string("a\"b"))), "\"a\\\"b\"");
  EXPECT_EQ(value_text(Value(0.30000000000000004)), "0.30000000000000004");
}

TEST(SamplePlan, RandomSamplesDependOnlyOnSeedAndIndex) {
  const std::vector<ParamSpec> ps = {parse_param("a=uniform(0,1)"), parse_param("b=uniform(-5,5)")};
  const SamplePlan p1 = SamplePlan::random(ps, 100, 42), p2 = SamplePlan::random(ps, 100, 42);
  const SamplePlan p3 = SamplePlan::random(ps, 100, 43), p4 = SamplePlan::random(ps, 10, 42);
  for (std::size_t i = 0; i < 100; ++i) {
    EXPECT_EQ(p1.values(i), p2.values(i));
    const double a = num(p1.values(i)[0]), b = num(p1.values(i)[1]);
    EXPECT_TRUE(a >= 0.0 && a < 1.0);
    EXPECT_TRUE(b >= -5.0 && b < 5.0);
    if (i < 10) {
      EXPECT_EQ(p4.values(i), p1.values(i));  // a longer sweep extends a shorter one
    }
  }
  EXPECT_NE(p1.values(0), p3.values(0));
  expect_input_error([&] { SamplePlan::random({parse_param("a=0:1:2")}, 5, 1); }, {"uniform(A,B)"});
  expect_input_error([&] { SamplePlan::random({}, 5, 1); }, {"at least one"});
  expect_input_error([&] { SamplePlan::grid({parse_param("a=uniform(0,1)")}); }, {"needs --random"});
}

// ---- the sweep ----

TEST(Sweep, TwoByThreeGridGivesSixSamplesPerCaseWithTheRightValues) {
  StudyDefinition d = short_def({"wind.magnitude=1:1:2", "wind.azimuth_deg=0:45:90"});
  const Sweep sw(d, 2);
  ASSERT_EQ(sw.sample_count(), 6u);
  ASSERT_EQ(sw.cases().size(), 3u);
  const double mags[6] = {1, 1, 1, 2, 2, 2}, azs[6] = {0, 45, 90, 0, 45, 90};
  for (std::size_t i = 0; i < 6; ++i) {
    const sim::Scenario sc = sw.sample_scenario(i);
    EXPECT_EQ(sc.wind.magnitude_N, mags[i]) << i;
    EXPECT_EQ(sc.wind.azimuth_deg, azs[i]) << i;
    EXPECT_EQ(sc.simulation.duration_s, 0.3);
  }
  RunSettings rs;
  rs.jobs = 2;
  const auto rows = run_sweep(sw, rs);
  ASSERT_EQ(rows.size(), 18u);
  const auto header = split_csv_line(sw.csv_header().substr(0, sw.csv_header().size() - 1));
  EXPECT_EQ(header[0], "sample");
  EXPECT_EQ(header[1], "wind.magnitude");
  EXPECT_EQ(header[2], "wind.azimuth_deg");
  EXPECT_EQ(header[3], "case");
  std::map<std::string, int> per_case;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto f = split_csv_line(rows[r].substr(0, rows[r].size() - 1));
    ASSERT_EQ(f.size(), header.size());
    const std::size_t sample = r / 3;
    EXPECT_EQ(f[0], std::to_string(sample));
    EXPECT_EQ(std::stod(f[1]), mags[sample]);
    EXPECT_EQ(std::stod(f[2]), azs[sample]);
    EXPECT_EQ(f[3], sw.cases()[r % 3].name);
    ++per_case[f[3]];
  }
  for (const auto& [name, n] : per_case) EXPECT_EQ(n, 6) << name;
}

TEST(Sweep, RowsAreIdenticalForOneAndTwoJobs) {
  const Sweep sw(short_def({"wind.magnitude=0:1.5:3", "gains.K_a=0.5:2:2.5"}, 0.4), 2);
  RunSettings one, two;
  one.jobs = 1;
  two.jobs = 2;
  const auto a = run_sweep(sw, one);
  const auto b = run_sweep(sw, two);
  ASSERT_EQ(a.size(), 18u);
  EXPECT_EQ(a, b);
}

TEST(Sweep, MergedShardsAreByteIdenticalToTheUnshardedRun) {
  const fs::path root = temp_dir("merge");
  StudyDefinition d = short_def({"wind.magnitude=0:0.5:3"}, 0.25);  // 7 samples: uneven shards
  d.cases = {"3", "1"};
  const Sweep sw(d, 2);
  const auto write = [&](const Shard& s, const fs::path& dir) {
    RunSettings rs;
    rs.jobs = 2;
    rs.shard = s;
    const auto rows = run_sweep(sw, rs);
    EXPECT_EQ(rows.size(), sw.run_count(s));
    write_sweep_files(dir.string(), sw.csv_header(), rows, sw.sweep_toml(s, rows),
                      sw.base_scenario_toml());
  };
  write({0, 1}, root / "full");
  std::vector<std::string> dirs;
  for (std::size_t i = 0; i < 3; ++i) {
    dirs.push_back((root / ("shard" + std::to_string(i))).string());
    write({i, 3}, dirs.back());
  }
  std::reverse(dirs.begin(), dirs.end());  // the order of the directories does not matter
  const MergedSweep m = merge_shards(dirs);
  write_sweep_files((root / "merged").string(), m.header, m.rows, m.sweep_toml, m.scenario_toml);
  EXPECT_EQ(read(root / "merged/results.csv"), read(root / "full/results.csv"));
  EXPECT_EQ(read(root / "merged/sweep.toml"), read(root / "full/sweep.toml"));
  EXPECT_EQ(read(root / "merged/scenario.toml"), read(root / "full/scenario.toml"));
  EXPECT_EQ(m.definition.cases, (std::vector<std::string>{"case3_saturation_awc", "case1_no_saturation"}));

  // Refusals: a missing shard, a shard twice, another sweep, a damaged shard, not a sweep dir.
  expect_input_error([&] { merge_shards({dirs[0], dirs[1]}); }, {"incomplete shard set", "missing shard(s) 0/3"});
  expect_input_error([&] { merge_shards({dirs[0], dirs[1], dirs[2], dirs[1]}); }, {"given twice"});
  expect_input_error([&] { merge_shards({dirs[0], (root / "full").string()}); }, {"shard counts differ"});
  {
    StudyDefinition other = d;
    other.params = {"wind.magnitude=0:0.5:2.5"};
    const Sweep sw2(other, 1);
    RunSettings rs;
    rs.shard = {0, 3};
    const auto rows = run_sweep(sw2, rs);
    write_sweep_files((root / "other0").string(), sw2.csv_header(), rows,
                      sw2.sweep_toml(rs.shard, rows), sw2.base_scenario_toml());
    expect_input_error([&] { merge_shards({dirs[2], dirs[1], (root / "other0").string()}); },
                       {"not a shard of the same sweep", "study.params"});
  }
  {
    const fs::path broken = root / "broken";
    fs::copy(dirs[1], broken);
    std::string csv = read(broken / "results.csv");
    csv = csv.substr(0, csv.rfind('\n', csv.size() - 2) + 1);  // drop the last row
    std::ofstream(broken / "results.csv", std::ios::binary) << csv;
    // The checksum in sweep.toml catches it first; with the checksum rewritten, the count.
    expect_input_error([&] { merge_shards({dirs[0], broken.string(), dirs[2]}); },
                       {"broken/results.csv: its checksum", "changed after the sweep"});
    rehash(broken);
    expect_input_error([&] { merge_shards({dirs[0], broken.string(), dirs[2]}); },
                       {"rows", "incomplete or damaged shard"});
  }
  // Edited values: each is refused naming the file, line and column, even
  // when the editor also rewrote the checksum.
  // Line 2 of shard 1's results.csv with `column` set to `value`.
  const auto tampered = [&](const std::string& column, const std::string& value) {
    const fs::path t = root / ("tampered_" + column);
    fs::remove_all(t);
    fs::copy(dirs[1], t);
    const auto recs = csv_records(read(t / "results.csv"));
    const auto header = split_csv_line(recs[0]);
    auto row = split_csv_line(recs[1]);
    const auto col = std::find(header.begin(), header.end(), column) - header.begin();
    row[static_cast<std::size_t>(col)] = value;
    std::string csv = recs[0] + "\n" + csv_line(row);
    for (std::size_t r = 2; r < recs.size(); ++r) csv += recs[r] + "\n";
    std::ofstream(t / "results.csv", std::ios::binary) << csv;
    return t.string();
  };
  {
    // A plausible edit: only the checksum can tell.
    const std::string t = tampered("distance_m", "1.5");
    expect_input_error([&] { merge_shards({dirs[0], t, dirs[2]}); }, {"its checksum"});
    rehash(t);
    EXPECT_NO_THROW(merge_shards({dirs[0], t, dirs[2]}));
  }
  {
    const std::string t = tampered("outcome", "Landed");
    rehash(t);
    expect_input_error([&] { merge_shards({dirs[0], t, dirs[2]}); },
                       {"tampered_outcome/results.csv: line 2, column outcome", "\"Landed\""});
  }
  {
    // Sample 1 of wind.magnitude=0:0.5:3 is 0.5: a row claiming 0.75 is not in the plan.
    const std::string t = tampered("wind.magnitude", "0.75");
    rehash(t);
    expect_input_error([&] { merge_shards({dirs[0], t, dirs[2]}); },
                       {"line 2, column wind.magnitude", "\"0.75\" is not the value of sample 1",
                        "(0.5)"});
  }
  {
    const std::string t = tampered("distance_m", "nan");
    rehash(t);
    expect_input_error([&] { merge_shards({dirs[0], t, dirs[2]}); },
                       {"line 2, column distance_m", "\"nan\"", "expected a finite number"});
  }
  {
    // A sample index beyond any integer type: refused naming the line and column.
    const std::string t = tampered("sample", "18446744073709551616");
    rehash(t);
    expect_input_error(
        [&] {
          merge_shards({dirs[0], t, dirs[2]});
        },
        {"tampered_sample/results.csv: line 2, column sample", "\"18446744073709551616\"",
         "expected a sample index below 7"});
  }
  {
    // A results.csv far larger than the rows its sweep.toml promises (checksum rewritten) is
    // refused by its size before it is read.
    const fs::path big = root / "big";
    fs::copy(dirs[1], big);
    std::string csv = read(big / "results.csv");
    const std::string row =
        csv.substr(csv.find('\n') + 1, csv.find('\n', csv.find('\n') + 1) - csv.find('\n'));
    std::string extra;
    for (int i = 0; i < 2000; ++i) extra += row;
    std::ofstream(big / "results.csv", std::ios::binary | std::ios::app) << extra;
    rehash(big);
    expect_input_error(
        [&] {
          merge_shards({dirs[0], big.string(), dirs[2]});
        },
        {"big/results.csv", "more than the limit of"});
  }
  // A forged shard count: bounded by the directories given, refused before any allocation.
  for (const std::string count : {"1000000000", "9223372036854775807"}) {
    std::vector<std::string> forged;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const fs::path f = root / ("forged" + std::to_string(i));
      fs::remove_all(f);
      fs::copy(dirs[i], f);
      std::string toml = read(f / "sweep.toml");
      const auto at = toml.find("count = 3\n");
      ASSERT_NE(at, std::string::npos) << toml;
      toml.replace(at, 9, "count = " + count);
      std::ofstream(f / "sweep.toml", std::ios::binary) << toml;
      forged.push_back(f.string());
    }
    expect_input_error(
        [&] { merge_shards(forged); },
        {("forged0/sweep.toml: shard.count = " + count).c_str(),
         "only 3 shard directories were given", ("a merge needs all " + count).c_str()});
  }
  expect_input_error([&] { merge_shards({(root / "nothing").string()}); }, {"no sweep.toml"});
  fs::remove_all(root);
}

TEST(Sweep, ArrayConventionsBroadcastAndIndex) {
  const Sweep bc(short_def({"gains.K_a=0:2.5:5"}), 1);
  EXPECT_EQ(bc.sample_scenario(1).controller.gains.K_a, Vec3(2.5, 2.5, 2.5));
  EXPECT_EQ(bc.sample_scenario(2).controller.gains.K_abar, 1.0);
  const Sweep ix(short_def({"gains.K_a[1]=0:2:2", "gains.K_omega[2]={0.5, 0.7}"}), 1);
  ASSERT_EQ(ix.sample_count(), 4u);
  const sim::Scenario s3 = ix.sample_scenario(3);
  EXPECT_EQ(s3.controller.gains.K_a, Vec3(1.0, 2.0, 1.0));
  EXPECT_EQ(s3.controller.gains.K_omega, Vec3(0.9605, 0.9605, 0.7));
  const Sweep ob(short_def({"obstacles[0].radius=0.3:0.1:0.5"}), 1);
  EXPECT_EQ(std::get<world::Cylinder>(ob.sample_scenario(2).obstacles.at(0)).radius_m, 0.5);
  // Only obstacle 0 changes: the others keep the base scenario's values.
  const sim::Scenario base = ob.sample_scenario(0);
  ASSERT_EQ(ob.sample_scenario(2).obstacles.size(), base.obstacles.size());
  for (std::size_t i = 1; i < base.obstacles.size(); ++i)
    EXPECT_EQ(std::get<world::Cylinder>(ob.sample_scenario(2).obstacles[i]).radius_m,
              std::get<world::Cylinder>(base.obstacles[i]).radius_m);
  const Sweep st(short_def({"controller.awc_loop={exact, one_sample_delay}"}), 1);
  EXPECT_EQ(st.sample_scenario(1).controller.awc_loop, control::AwcLoop::OneSampleDelay);
}

TEST(Sweep, RandomSweepIsTheSameWhateverTheShard) {
  StudyDefinition d = short_def({"wind.azimuth_deg=uniform(0,360)", "wind.magnitude=uniform(0,3)"});
  d.random = 5;
  d.seed = 7;
  d.cases = {"2"};
  const Sweep sw(d, 2);
  ASSERT_EQ(sw.sample_count(), 5u);
  RunSettings all, s1;
  s1.shard = {1, 2};
  const auto a = run_sweep(sw, all);
  const auto b = run_sweep(sw, s1);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0], a[1]);
  EXPECT_EQ(b[1], a[3]);
  EXPECT_EQ(sw.sample_scenario(4).wind.azimuth_deg, num(sw.sample_values(4)[0]));
}

TEST(Sweep, BadKeysAndValuesAreRejectedBeforeAnyRun) {
  expect_input_error([] { Sweep(short_def({"wind.magnitud=0:1:3"})); },
                     {"--param \"wind.magnitud=0:1:3\"", "unknown key \"wind.magnitud\"",
                      "did you mean \"magnitude\""});
  expect_input_error([] { Sweep(short_def({"gainz.K_a=0:1:3"})); }, {"unknown key", "gains"});
  expect_input_error([] { Sweep(short_def({"wind.magnitude=-1:1:3"})); },
                     {"wind.magnitude = -1", "expected a value in [0, 10000]"});
  expect_input_error([] { Sweep(short_def({"wind.magnitude=0:0:3"})); }, {"STEP is 0"});
  expect_input_error([] { Sweep(short_def({"gains.K_a[3]=0:1:2"})); }, {"index 3 is out of range"});
  expect_input_error([] { Sweep(short_def({"wind.magnitude=0:1:2", "wind.magnitude=0:1:3"})); },
                     {"set the same value"});
  expect_input_error([] { Sweep(short_def({"gains.K_a=0:1:2", "gains.K_a[0]=0:1:3"})); },
                     {"set the same value"});
  // A cross-check that only some samples fail names the first failing sample.
  expect_input_error([] { Sweep(short_def({"wind.t_start=0:1:3", "wind.t_end=2:1:3"})); },
                     {"sample 6 (wind.t_start=3, wind.t_end=2)", "expected t_end >= t_start"});
  expect_input_error([] { Sweep(short_def({"controller.awc_loop={exact, nope}"})); },
                     {"sample 1", "awc_loop"});
  StudyDefinition bad_case = short_def({"wind.magnitude=0:1:1"});
  bad_case.cases = {"4"};
  expect_input_error([&] { Sweep{bad_case}; }, {"--cases", "no case \"4\""});
  StudyDefinition bad_set = short_def({});
  bad_set.sets = {"wind.magnitude"};
  expect_input_error([&] { Sweep{bad_set}; }, {"--set"});
  expect_input_error([] { parse_shard("2/2"); }, {"0 <= I < N"});
  expect_input_error([] { parse_shard("a/2"); }, {"I/N"});
  EXPECT_EQ(parse_shard("1/4").count, 4u);
}

TEST(Sweep, SweepTomlIsAStudyFileThatReproducesTheSweep) {
  const fs::path root = temp_dir("rerun");
  StudyDefinition d = short_def({"wind.magnitude=0:1:1"}, 0.2);
  d.name = "rerun";
  d.cases = {"case2_saturation_no_awc"};
  const Sweep sw(d, 1);
  fs::create_directories(root);
  std::ofstream(root / "sweep.toml") << sw.sweep_toml({}, std::vector<std::string>(2));
  const StudyDefinition back = read_study_file((root / "sweep.toml").string());
  const Sweep again(back, 1);
  EXPECT_EQ(again.sweep_toml({}, std::vector<std::string>(2)), sw.sweep_toml({}, std::vector<std::string>(2)));
  EXPECT_EQ(run_sweep(again, {}), run_sweep(sw, {}));
  fs::remove_all(root);
}

TEST(Study, StudyFileErrorsAndCommandLineCombination) {
  const fs::path root = temp_dir("studyfile");
  fs::create_directories(root);
  std::ofstream(root / "bad.toml") << "[study]\nparms = [\"a=0:1:2\"]\n";
  expect_input_error([&] { read_study_file((root / "bad.toml").string()); },
                     {"bad.toml:2:", "unknown key \"study.parms\"", "did you mean \"params\""});
  std::ofstream(root / "bad2.toml") << "[study]\nrandom = \"x\"\n";
  expect_input_error([&] { read_study_file((root / "bad2.toml").string()); }, {"study.random"});
  EXPECT_EQ(combine_params({"a=0:1:5", "b=0:1:2"}, {"a=0:5:5", "c=1:1:2"}),
            (std::vector<std::string>{"a=0:5:5", "b=0:1:2", "c=1:1:2"}));
  fs::remove_all(root);
}

TEST(Output, CsvQuotingRoundTrips) {
  const std::vector<std::string> f = {"a", "b,c", "d\"e", ""};
  const std::string line = csv_line(f);
  EXPECT_EQ(line, "a,\"b,c\",\"d\"\"e\",\n");
  EXPECT_EQ(split_csv_line(line.substr(0, line.size() - 1)), f);
}

TEST(Output, ProgressStatusText) {
  EXPECT_EQ(ProgressReporter::status(45, 90, 9.0, "runs"), "45/90 runs (50.0 %), 5.0 runs/s, ETA 9 s");
  EXPECT_EQ(ProgressReporter::status(90, 90, 125.0, "runs"),
            "90/90 runs (100.0 %), 0.7 runs/s, took 2:05 min");
  EXPECT_EQ(ProgressReporter::status(0, 10, 1.0, "runs"), "0/10 runs (0.0 %), 0.0 runs/s, ETA ?");
}

TEST(Output, GnuplotScriptNamesEveryParameterAndCase) {
  SweepLayout l;
  l.name = "t";
  l.params = {parse_param("wind.magnitude=0:1:2"), parse_param("controller.awc_loop={exact,one_sample_delay}")};
  l.case_names = {"c1", "c2"};
  const std::string s = gnuplot_script(l);
  for (const char* frag : {"distance_vs_wind.magnitude.png", "outcome_vs_controller.awc_loop.png",
                           "cases[2] = 'c2'", "every ncases::(i-1)", "'one_sample_delay' 1"})
    EXPECT_NE(s.find(frag), std::string::npos) << frag;
  EXPECT_EQ(plot_files(l).size(), 4u);
  // The script's column numbers (1-based) match the results.csv header.
  const auto& mc = metric_columns();
  const auto col = [&](const char* name) {
    return l.params.size() + 3 + static_cast<std::size_t>(std::find(mc.begin(), mc.end(), name) - mc.begin());
  };
  EXPECT_NE(s.find("dist_col = " + std::to_string(col("distance_m")) + "\n"), std::string::npos);
  EXPECT_NE(s.find("outcome_col = " + std::to_string(col("outcome")) + "\n"), std::string::npos);
  EXPECT_NE(s.find("case_col = " + std::to_string(l.params.size() + 2) + "\n"), std::string::npos);
}

TEST(Sweep, AStopRequestEndsTheSweepWithoutRows) {
  const Sweep sw(short_def({"wind.magnitude=0:1:3"}), 1);
  std::atomic<bool> stop{true};
  RunSettings rs;
  rs.stop_requested = &stop;
  EXPECT_THROW(run_sweep(sw, rs), SweepInterrupted);
  stop = false;
  EXPECT_EQ(run_sweep(sw, rs).size(), 12u);
}

TEST(Sweep, AShardValidatesOnlyItsOwnSamples) {
  // Sample 1 (duration -1) is invalid; its first value (sample 0) is valid.
  StudyDefinition d;
  d.name = "test";
  d.params = {"simulation.duration={0.2, -1, 0.3, 0.4}"};
  expect_input_error([&] { Sweep sw(d, 1); }, {"sample 1", "duration"});
  expect_input_error([&] { Sweep sw(d, 1, parse_shard("1/2")); }, {"sample 1", "duration"});
  const Sweep s0(d, 1, parse_shard("0/2"));  // samples 0 and 2 only
  RunSettings rs;
  rs.shard = parse_shard("0/2");
  EXPECT_EQ(run_sweep(s0, rs).size(), 2u * 3u);
}

TEST(Sweep, AResumedSweepRunsOnlyTheMissingRowsAndGivesTheSameRows) {
  const Sweep sw(short_def({"wind.magnitude=0:1:3"}), 1);
  const fs::path dir = temp_dir("journal");
  fs::create_directories(dir);
  const std::string path = (dir / kRowJournalName).string();
  const Shard all;
  std::vector<std::string> full;
  {
    RowJournal j(path, sw, all, false);
    RunSettings rs;
    rs.journal = &j;
    full = run_sweep(sw, rs);
    EXPECT_EQ(j.rows(), 12u);
  }
  // Keep the header and 5 records, then a torn 6th (a process killed mid-write).
  const std::string text = read(dir / kRowJournalName);
  std::size_t cut = text.find('\n') + 1;
  for (int i = 0; i < 5; ++i) cut = text.find('\n', text.find(' ', cut)) + 1;
  // Records end with the row's '\n'; a torn one ends anywhere.
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text.substr(0, cut + 17);
  }
  RowJournal j(path, sw, all, true);
  EXPECT_EQ(j.done().size(), 5u);
  RunSettings rs;
  rs.journal = &j;
  EXPECT_EQ(run_sweep(sw, rs), full);
  EXPECT_EQ(j.rows(), 12u);
  // The journal now holds every row once: a second resume runs nothing.
  RowJournal again(path, sw, all, true);
  EXPECT_EQ(again.done().size(), 12u);
  // Another sweep's journal is refused with --resume.
  const Sweep other(short_def({"wind.magnitude=0:1:2"}), 1);
  expect_input_error([&] { RowJournal k(path, other, all, true); }, {"--resume", "another sweep"});
  fs::remove_all(dir);
}

TEST(Bench, ProbesDoTheirWorkAndReportTheUnitsCounted) {
  // What `awquad bench` runs under callgrind: the paper's 1501 scans of 504 rays.
  testing::internal::CaptureStdout();
  EXPECT_EQ(awquad::study::run_probe("paper-ray"), 0);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "units 756504\n");
  // The planner's probe flies the bench scene's case 3 with grid_astar for the whole 30 s
  // (30 001 control steps: no fault ends it early) and counts those steps.
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  EXPECT_EQ(awquad::study::run_probe("planner-step"), 0);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "units 30001\n");
  EXPECT_NE(testing::internal::GetCapturedStderr().find("probe planner-step"), std::string::npos);
  const sim::Scenario planner = awquad::study::planner_scenario();
  EXPECT_EQ(planner.guidance_choice.kind, "grid_astar");
  testing::internal::CaptureStderr();
  EXPECT_EQ(awquad::study::run_probe("no-such-probe"), 2);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("unknown probe"), std::string::npos);
}

namespace {

/// The rows of a full journal of `sw` (12 runs), in (sample, case) order, and the journal's
/// header line.
std::pair<std::vector<std::string>, std::string> full_rows(const Sweep& sw,
                                                           const std::string& path) {
  std::vector<std::string> rows;
  {
    RowJournal j(path, sw, Shard{}, false);
    RunSettings rs;
    rs.journal = &j;
    rows = run_sweep(sw, rs);
  }
  const std::string text = read(path);
  return {rows, text.substr(0, text.find('\n') + 1)};
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

}  // namespace

// A record with a valid checksum whose key did not match its row (or whose row was short)
// was used as it was: one row lost, another duplicated. The checksum now covers the key, and
// a record's row must be one CSV line of the sweep's columns whose sample and case are the
// key's. The first record that fails is dropped with all after it; those runs are run again.
TEST(Sweep, AJournalRecordMustMatchItsKeyAndTheSweepsColumns) {
  const Sweep sw(short_def({"wind.magnitude=0:1:3"}), 1);
  const fs::path dir = temp_dir("journal_records");
  fs::create_directories(dir);
  const std::string path = (dir / kRowJournalName).string();
  const auto [full, header] = full_rows(sw, path);
  ASSERT_EQ(full.size(), 12u);
  const auto key = [](std::size_t k) { return RowJournal::Key{k / 3, k % 3}; };
  const auto good = [&](std::size_t k) { return RowJournal::record(k / 3, k % 3, full[k]); };
  std::string short_row = full[1];
  short_row.erase(short_row.rfind(','));  // one field fewer
  short_row += '\n';
  std::string row_of_sample_0 = full[3];  // sample 1, case 0: claims sample 0
  row_of_sample_0.replace(0, row_of_sample_0.find(','), "0");
  const struct {
    const char* what;
    std::string bad;  // the record after the good records 0..2
  } cases[] = {
      {"a row filed under another key (valid checksum)", RowJournal::record(1, 1, full[3])},
      {"the row of another sample in its own key's slot",
       RowJournal::record(1, 0, row_of_sample_0)},
      {"a short row", RowJournal::record(1, 0, short_row)},
      {"two rows in one record", RowJournal::record(1, 0, full[3] + full[4])},
      {"a key outside the sweep", RowJournal::record(9, 0, full[3])},
      {"a case outside the sweep", RowJournal::record(1, 3, full[3])},
      {"a duplicate", good(0)},
      {"the checksum of the row alone (format 1)",
       "1 0 " + std::to_string(full[3].size()) + " " + fnv1a64_hex(full[3]) + " " + full[3]},
      {"a number with a sign", "+" + good(3)},
      {"a row without its newline",
       RowJournal::record(1, 0, full[3].substr(0, full[3].size() - 1))},
  };
  for (const auto& c : cases) {
    write_text(path, header + good(0) + good(1) + good(2) + c.bad + good(4) + good(5));
    const std::size_t before = read(path).size();
    RowJournal j(path, sw, Shard{}, true);
    EXPECT_EQ(j.done().size(), 3u) << c.what;
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(j.done().at(key(k)), full[k]) << c.what;
    EXPECT_EQ(j.dropped_bytes(), before - (header + good(0) + good(1) + good(2)).size()) << c.what;
    RunSettings rs;
    rs.journal = &j;
    EXPECT_EQ(run_sweep(sw, rs), full) << c.what;
    RowJournal again(path, sw, Shard{}, true);
    EXPECT_EQ(again.done().size(), 12u) << c.what << ": the journal holds every row once";
    EXPECT_EQ(again.dropped_bytes(), 0u) << c.what;
  }
  // A shard's journal keeps only the samples of its shard.
  const Shard half = parse_shard("1/2");
  const Sweep sh(short_def({"wind.magnitude=0:1:3"}), 1, half);
  {
    RowJournal j(path, sh, half, false);
    j.append(1, 0, full[3]);
    j.append(0, 0, full[0]);  // sample 0 belongs to shard 0/2
    j.append(3, 0, full[9]);
  }
  RowJournal j(path, sh, half, true);
  EXPECT_EQ(j.done().size(), 1u);
  fs::remove_all(dir);
}

// What is at OUT/results.partial must be a journal file: a link is never followed (a fresh
// start replaces it, --resume refuses it), a directory is refused.
TEST(Sweep, AJournalThatIsALinkOrADirectoryIsNeverFollowed) {
  const Sweep sw(short_def({"wind.magnitude=0:1:3"}), 1);
  const fs::path dir = temp_dir("journal_links");
  fs::create_directories(dir);
  const std::string path = (dir / kRowJournalName).string();
  std::ofstream(dir / "victim.txt") << "precious";
  fs::create_symlink(dir / "victim.txt", path);
  expect_input_error([&] { RowJournal j(path, sw, Shard{}, true); },
                     {"results.partial", "symbolic link"});
  {
    RowJournal j(path, sw, Shard{}, false);
    j.append(0, 0, "0,x\n");
  }
  EXPECT_EQ(read(dir / "victim.txt"), "precious");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(path)));
  // A hard link shares the bytes of another name: not appended to.
  fs::create_hard_link(path, dir / "other");
  expect_input_error([&] { RowJournal j(path, sw, Shard{}, true); },
                     {"results.partial", "hard links"});
  fs::remove(path);
  fs::remove(dir / "other");
  fs::create_directories(path);
  for (const bool resume : {false, true})
    expect_input_error([&] { RowJournal j(path, sw, Shard{}, resume); },
                       {"results.partial", "directory"});
  fs::remove_all(dir);
}
