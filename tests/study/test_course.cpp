// awquad course (docs/course.md): the statistics against closed forms and published values,
// the summary against a hand count of a small results.csv, and the command line (determinism
// over --jobs and shards + merge, and its errors), run through the binary at a tiny size.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include <fstream>

#include "awquad/study/course.hpp"
#include "awquad/study/outputs.hpp"
#include "awquad/study/table.hpp"
#include "support/files.hpp"
#include "support/session.hpp"

#ifndef AWQUAD_BIN
#define AWQUAD_BIN ""
#endif

using namespace awquad;
using namespace awquad::study;
namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) { return awquad::test::read_text(p); }

}  // namespace

TEST(CourseStatistics, WilsonIntervalClosedFormsAndPublishedValues) {
  const double z = kZ95, z2 = z * z;
  for (const std::size_t n : {1u, 7u, 20u, 200u}) {
    // k = 0: [0, z^2 / (n + z^2)]; k = n: [n / (n + z^2), 1].
    const Interval lo = wilson_interval(0, n);
    EXPECT_EQ(lo.lo, 0.0);
    EXPECT_NEAR(lo.hi, z2 / (static_cast<double>(n) + z2), 1e-15);
    const Interval hi = wilson_interval(n, n);
    EXPECT_NEAR(hi.lo, static_cast<double>(n) / (static_cast<double>(n) + z2), 1e-15);
    EXPECT_EQ(hi.hi, 1.0);
    // Mirror symmetry: [l, u] of k is [1 - u, 1 - l] of n - k.
    for (std::size_t k = 0; k <= n; k += (n > 20 ? 37 : 1)) {
      const Interval a = wilson_interval(k, n), b = wilson_interval(n - k, n);
      EXPECT_NEAR(a.lo, 1.0 - b.hi, 1e-14);
      EXPECT_NEAR(a.hi, 1.0 - b.lo, 1e-14);
    }
  }
  // Newcombe (1998), "Two-sided confidence intervals for the single proportion", Table II,
  // the score method without continuity correction.
  struct Case { std::size_t k, n; double lo, hi; };
  for (const Case c : {Case{81, 263, 0.2553, 0.3662}, Case{15, 148, 0.0624, 0.1605},
                       Case{0, 20, 0.0, 0.1611}, Case{1, 29, 0.0061, 0.1718}}) {
    const Interval w = wilson_interval(c.k, c.n);
    EXPECT_NEAR(w.lo, c.lo, 5e-5) << c.k << "/" << c.n;
    EXPECT_NEAR(w.hi, c.hi, 5e-5) << c.k << "/" << c.n;
  }
}

TEST(CourseStatistics, PairedDifferenceInterval) {
  // phi = 0 (both * neither == a_only * b_only): the interval is Newcombe's hybrid of the two
  // Wilson intervals, d -+ sqrt(...) with the cross term gone.
  {
    const std::size_t both = 4, a_only = 2, b_only = 2, neither = 1;
    const std::size_t n = both + a_only + b_only + neither;
    const Interval A = wilson_interval(both + a_only, n), B = wilson_interval(both + b_only, n);
    const double pa = 6.0 / 9.0, pb = 6.0 / 9.0;
    const Interval d = paired_difference_interval(both, a_only, b_only, neither);
    EXPECT_NEAR(d.lo, -std::hypot(pa - A.lo, B.hi - pb), 1e-15);
    EXPECT_NEAR(d.hi, std::hypot(A.hi - pa, pb - B.lo), 1e-15);
  }
  // Symmetric table (a_only == b_only): symmetric about 0; more discordance, a wider interval.
  const Interval s1 = paired_difference_interval(10, 3, 3, 10);
  const Interval s2 = paired_difference_interval(7, 6, 6, 7);
  EXPECT_NEAR(s1.lo, -s1.hi, 1e-15);
  EXPECT_LT(s1.hi, s2.hi);
  // Swapping A and B mirrors the interval.
  const Interval ab = paired_difference_interval(20, 9, 2, 5), ba = paired_difference_interval(20, 2, 9, 5);
  EXPECT_NEAR(ab.lo, -ba.hi, 1e-15);
  EXPECT_NEAR(ab.hi, -ba.lo, 1e-15);
  EXPECT_GT(ab.lo, 0.0);  // 9 vs 2 discordant of 36: A better, the interval excludes 0
  EXPECT_LT(ab.lo, 7.0 / 36.0);
  EXPECT_GT(ab.hi, 7.0 / 36.0);
}

TEST(CourseStatistics, McNemarExactP) {
  EXPECT_EQ(mcnemar_exact_p(0, 0), 1.0);
  EXPECT_NEAR(mcnemar_exact_p(3, 0), 0.25, 1e-15);           // 2 * 1/8
  EXPECT_NEAR(mcnemar_exact_p(1, 5), 2.0 * 7.0 / 64.0, 1e-15);  // 2 * (1 + 6) / 2^6
  EXPECT_NEAR(mcnemar_exact_p(2, 1), 1.0, 1e-15);             // 2 * (1 + 3) / 8, capped
  EXPECT_NEAR(mcnemar_exact_p(10, 0), 2.0 / 1024.0, 1e-15);
  EXPECT_EQ(mcnemar_exact_p(4, 7), mcnemar_exact_p(7, 4));
}

TEST(CourseStatistics, Median) {
  EXPECT_FALSE(median({}).has_value());
  EXPECT_EQ(*median({3.0}), 3.0);
  EXPECT_EQ(*median({9.0, 1.0, 5.0}), 5.0);
  EXPECT_EQ(*median({4.0, 1.0, 3.0, 2.0}), 2.5);
}

// Four layouts x two cases, counted by hand; the second case's name is hostile text.
TEST(CourseSummary, MatchesAHandCountOfASmallResultsCsv) {
  const std::string csv =
      "sample,course.layout,case,outcome,arrival_time_s,distance_at_arrival_m,saturated_percent\n"
      "0,0,A,arrived,8,9,10\n"
      "0,0,\"b|<x>\"\"\",collision,,,50\n"
      "1,1,A,arrived,10,11,20\n"
      "1,1,\"b|<x>\"\"\",arrived,9,10,30\n"
      "2,2,A,stalled,,,0\n"
      "2,2,\"b|<x>\"\"\",arrived,12,14,40\n"
      "3,3,A,arrived,7,8,30\n"
      "3,3,\"b|<x>\"\"\",flipped,,,80\n";
  const CourseSummary s = summarize_course(csv);
  ASSERT_EQ(s.layouts, 4u);
  ASSERT_EQ(s.cases.size(), 2u);
  const CaseSummary& a = s.cases[0];
  const CaseSummary& b = s.cases[1];
  EXPECT_EQ(a.name, "A");
  EXPECT_EQ(b.name, "b|<x>\"");
  // outcome order: arrived, collision, stalled, flipped, diverged, timeout
  EXPECT_EQ(a.outcome_counts, (std::vector<std::size_t>{3, 0, 1, 0, 0, 0}));
  EXPECT_EQ(b.outcome_counts, (std::vector<std::size_t>{2, 1, 0, 1, 0, 0}));
  EXPECT_EQ(a.runs, 4u);
  EXPECT_EQ(a.successes, 3u);
  EXPECT_EQ(a.rate(0), 0.75);
  EXPECT_EQ(b.rate(1), 0.25);
  EXPECT_EQ(*a.median_time_s, 8.0);       // of 8, 10, 7
  EXPECT_EQ(*a.median_distance_m, 9.0);   // of 9, 11, 8
  EXPECT_EQ(*b.median_time_s, 10.5);      // of 9, 12
  EXPECT_EQ(*b.median_distance_m, 12.0);  // of 10, 14
  EXPECT_EQ(a.mean_saturated_percent, 15.0);
  EXPECT_EQ(b.mean_saturated_percent, 50.0);
  EXPECT_EQ(a.success_ci.lo, wilson_interval(3, 4).lo);
  ASSERT_EQ(s.pairs.size(), 1u);
  const PairedComparison& p = s.pairs[0];
  EXPECT_EQ(p.layouts, 4u);
  EXPECT_EQ(p.both, 1u);     // layout 1
  EXPECT_EQ(p.a_only, 2u);   // layouts 0 and 3
  EXPECT_EQ(p.b_only, 1u);   // layout 2
  EXPECT_EQ(p.neither, 0u);
  EXPECT_EQ(p.difference, 0.25);
  EXPECT_EQ(p.mcnemar_p, 1.0);

  // The tables carry the same numbers, and the hostile name only escaped.
  const StudyDefinition def;
  const std::string md = course_table_md(s, def);
  EXPECT_NE(md.find("| A | 4 | 75.0 | [30.1, 95.4] | 0.0 | 25.0 | 0.0 | 0.0 | 0.0 | – | 9.00 | "
                    "8.00 | – | – | – | – | 15.0 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| b\\|<x>\" | 4 | 50.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| A | – | b\\|<x>\" | 4 | 1 | 2 | 1 | 0 | +25.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("**Primary metric (declared before the run): success"), std::string::npos)
      << md;
  const std::string json = course_summary_json(s, def);
  EXPECT_NE(json.find("\"name\": \"b|\\u003cx>\\\"\""), std::string::npos) << json;
  const std::vector<std::string> rows = csv_records(course_table_csv(s));
  ASSERT_EQ(rows.size(), 3u);
  const std::vector<std::string> row_b = split_csv_line(rows[2]);
  EXPECT_EQ(row_b[0], "b|<x>\"");
  EXPECT_EQ(row_b[2], "2");
}

// Two seeds x two layouts x three cases (the reference, none, mraw), counted by hand: the
// comparisons against the reference and none, retention, the arrival-time pairs, Holm over the
// table, and each seed alone beside the pooled result.
TEST(CourseSummary, ComparesWithTheReferenceAndNonePerSeedAndPooled) {
  const std::string csv =
      "sample,course.seed,course.layout,case,saturation,awc,antiwindup,outcome,arrival_time_s,"
      "distance_at_arrival_m,saturated_percent,convergence_time_s\n"
      "0,1,0,ref,0,0,none,arrived,5,6,0,1\n"
      "0,1,0,plain,1,0,none,arrived,8,7,10,4\n"
      "0,1,0,mraw,1,0,mraw,arrived,5.5,6,10,1.5\n"
      "1,1,1,ref,0,0,none,arrived,6,6,0,1\n"
      "1,1,1,plain,1,0,none,collision,,,10,\n"
      "1,1,1,mraw,1,0,mraw,arrived,6.5,6,10,1\n"
      "2,2,0,ref,0,0,none,collision,,,0,\n"
      "2,2,0,plain,1,0,none,arrived,9,7,10,5\n"
      "2,2,0,mraw,1,0,mraw,stalled,,,10,\n"
      "3,2,1,ref,0,0,none,arrived,4,6,0,1\n"
      "3,2,1,plain,1,0,none,arrived,7,7,10,3\n"
      "3,2,1,mraw,1,0,mraw,arrived,4,6,10,1\n";
  const CourseSummary s = summarize_course(csv, PrimaryMetric::Arrival);
  EXPECT_EQ(s.layouts, 4u);  // (seed, layout): layout 0 of seed 1 is not layout 0 of seed 2
  ASSERT_TRUE(s.reference && s.none);
  EXPECT_EQ(*s.reference, "ref");
  EXPECT_EQ(*s.none, "plain");
  // Retention: ref solves 3 layouts; plain keeps 2 of them, mraw 3.
  EXPECT_EQ(*s.cases[1].retained, 2u);
  EXPECT_EQ(*s.cases[1].reference_successes, 3u);
  EXPECT_EQ(*s.cases[2].retained, 3u);
  EXPECT_EQ(s.cases[2].retention_ci->lo, stats::clopper_pearson(3, 3).lo);
  // plain vs ref, mraw vs ref, mraw vs plain.
  ASSERT_EQ(s.pairs.size(), 3u);
  EXPECT_EQ(s.pairs[0].a, "plain");
  EXPECT_EQ(s.pairs[0].against, "reference");
  EXPECT_EQ(s.pairs[1].a, "mraw");
  EXPECT_EQ(s.pairs[2].a, "mraw");
  EXPECT_EQ(s.pairs[2].b, "plain");
  EXPECT_EQ(s.pairs[2].against, "none");
  const PairedComparison& mp = s.pairs[2];
  EXPECT_EQ(mp.both, 2u);    // seed 1 layout 0, seed 2 layout 1
  EXPECT_EQ(mp.a_only, 1u);  // seed 1 layout 1
  EXPECT_EQ(mp.b_only, 1u);  // seed 2 layout 0
  const Interval ci = stats::paired_difference_exact(1, 1, 4);
  EXPECT_EQ(mp.ci.lo, ci.lo);
  EXPECT_EQ(mp.ci.hi, ci.hi);
  // Arrival (and convergence) on the layouts both arrive: d = -2.5, -3 -> median -2.75.
  ASSERT_EQ(mp.metrics.size(), 2u);
  EXPECT_EQ(course_metrics()[mp.metrics[0].metric].key, std::string("arrival"));
  EXPECT_EQ(mp.metrics[0].pairs, 2u);
  EXPECT_EQ(*mp.metrics[0].median_difference, -2.75);
  EXPECT_EQ(*mp.metrics[1].median_difference, -2.25);  // convergence: -2.5, -2
  // Holm over the three McNemar p-values of the table.
  const std::vector<double> holm =
      stats::holm_adjust({s.pairs[0].mcnemar_p, s.pairs[1].mcnemar_p, s.pairs[2].mcnemar_p});
  for (std::size_t q = 0; q < 3; ++q) EXPECT_EQ(s.pairs[q].mcnemar_p_holm, holm[q]);
  // Each seed alone.
  ASSERT_EQ(s.per_seed.size(), 2u);
  EXPECT_EQ(s.per_seed[0].first, "1");
  EXPECT_EQ(s.per_seed[0].second.layouts, 2u);
  EXPECT_EQ(s.per_seed[0].second.pairs[2].a_only, 1u);
  EXPECT_EQ(s.per_seed[1].second.pairs[2].b_only, 1u);
  StudyDefinition def;
  def.description = "x; primary metric: arrival";
  EXPECT_EQ(course_primary(def), PrimaryMetric::Arrival);
  const std::string md = course_table_md(s, def);
  EXPECT_NE(md.find("**Primary metric (declared before the run): arrival"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| A | against | B | seed 1 | seed 2 | pooled |"), std::string::npos) << md;
  EXPECT_NE(md.find("Holm-adjusted over the 3 comparisons"), std::string::npos) << md;
  const std::string json = course_summary_json(s, def);
  EXPECT_NE(json.find("\"per_seed\": ["), std::string::npos);
  EXPECT_NE(json.find("\"seed\": \"2\""), std::string::npos);
}

TEST(CourseSummary, RejectsResultsItCannotCount) {
  EXPECT_THROW(summarize_course("sample,case,outcome\n0,A,arrived\n"), InputError);  // columns
  const std::string head = "sample,case,outcome,arrival_time_s,distance_at_arrival_m,saturated_percent\n";
  EXPECT_THROW(summarize_course(head + "0,A,landed,,,0\n"), InputError);
  EXPECT_THROW(summarize_course(head + "0,A,arrived,,,0\n"), InputError);  // arrival without a time
  EXPECT_THROW(summarize_course(head + "0,A,collision,,,0\n0,A,collision,,,0\n"), InputError);
}

TEST(CourseDefinition, IsASweepOverTheLayouts) {
  CourseOptions o;
  o.count = 7;
  o.seed = 3;
  o.family = "wall_gap";
  o.gap_m = 1.5;
  const StudyDefinition d = course_definition(o);
  EXPECT_EQ(d.name, "course_wall_gap");
  EXPECT_EQ(d.params, (std::vector<std::string>{"course.layout=0:1:6"}));
  EXPECT_TRUE(is_course(d));
  const auto has = [&](const std::string& s) {
    return std::find(d.sets.begin(), d.sets.end(), s) != d.sets.end();
  };
  EXPECT_TRUE(has("course.family=\"wall_gap\""));
  EXPECT_TRUE(has("course.seed=3"));
  EXPECT_TRUE(has("course.gap=1.5"));
  EXPECT_TRUE(has("ground.enabled=true"));
  EXPECT_TRUE(has("ground.z=5.0"));  // the paper's start z = 3 plus the band margin 2 m
  EXPECT_TRUE(has("stall.enabled=true"));
  EXPECT_TRUE(has("obstacles=[]"));
  StudyDefinition sweep;
  sweep.params = {"wind.magnitude=0:1:3"};
  EXPECT_FALSE(is_course(sweep));
}

// ---- the command line ----

namespace {

awquad::test::SessionResult awquad_run(std::vector<std::string> args, double limit_s = 120) {
  args.insert(args.begin(), AWQUAD_BIN);
  return awquad::test::run_in_session(args, limit_s);
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = awquad::test::fresh_temp_path("test_course", name);
  fs::create_directories(d);
  return d;
}

}  // namespace

// The same files, byte for byte, for -j 1, -j 2, and two shards merged.
TEST(CourseCommand, DeterministicOverJobsAndShards) {
  ASSERT_STRNE(AWQUAD_BIN, "") << "built without the awquad binary";
  const fs::path dir = temp_dir("determinism");
  const std::vector<std::string> base = {"course", "--count", "5", "--seed", "4",
                                         "--set", "simulation.duration=4", "--no-plots", "-q"};
  const auto run = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    a.push_back("--out");
    a.push_back((dir / out).string());
    const auto r = awquad_run(a);
    EXPECT_EQ(r.status, 0) << out << ": " << r.err;
  };
  run("j1", {"-j", "1"});
  run("j2", {"-j", "2"});
  run("s0", {"-j", "1", "--shard", "0/2"});
  run("s1", {"-j", "2", "--shard", "1/2"});
  const auto m = awquad_run({"merge", (dir / "s0").string(), (dir / "s1").string(), "--out",
                             (dir / "merged").string(), "--no-plots", "-q"});
  ASSERT_EQ(m.status, 0) << m.err;
  for (const char* f : {"results.csv", "table.md", "table.csv", "summary.json", "sweep.toml"}) {
    const std::string want = read(dir / "j1" / f);
    ASSERT_FALSE(want.empty()) << f;
    EXPECT_EQ(read(dir / "j2" / f), want) << f << " differs with -j 2";
    EXPECT_EQ(read(dir / "merged" / f), want) << f << " differs after a merge of shards";
  }
  EXPECT_FALSE(fs::exists(dir / "s0" / "table.md")) << "a shard makes no tables; merge does";

  // The table's counts are those of results.csv.
  const auto records = csv_records(read(dir / "j1" / "results.csv"));
  ASSERT_EQ(records.size(), 1u + 5u * 3u);
  const auto header = split_csv_line(records[0]);
  const auto col = static_cast<std::size_t>(
      std::find(header.begin(), header.end(), "outcome") - header.begin());
  std::size_t arrived_case1 = 0;
  for (std::size_t r = 1; r < records.size(); ++r) {
    const auto f = split_csv_line(records[r]);
    if (f[2] == "case1_no_saturation" && f[col] == "arrived") ++arrived_case1;
  }
  const auto table = csv_records(read(dir / "j1" / "table.csv"));
  ASSERT_EQ(table.size(), 4u);
  EXPECT_EQ(split_csv_line(table[1])[0], "case1_no_saturation");
  EXPECT_EQ(split_csv_line(table[1])[2], std::to_string(arrived_case1));
  fs::remove_all(dir);
}

// --seeds: one sweep over course.seed and course.layout; the tables pool them and add the
// replication table; the declared primary metric survives shards and merge.
TEST(CourseCommand, SeveralSeedsSideBySideAndTheirPrimaryMetric) {
  ASSERT_STRNE(AWQUAD_BIN, "") << "built without the awquad binary";
  const fs::path dir = temp_dir("seeds");
  const std::vector<std::string> base = {"course",     "--count", "2",
                                         "--seeds",    "3:4",     "--primary",
                                         "arrival",    "--set",   "simulation.duration=4",
                                         "--no-plots", "-q",      "-j",
                                         "1"};
  const auto run = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    a.push_back("--out");
    a.push_back((dir / out).string());
    const auto r = awquad_run(a);
    EXPECT_EQ(r.status, 0) << out << ": " << r.err;
  };
  run("all", {});
  run("s0", {"--shard", "0/2"});
  run("s1", {"--shard", "1/2"});
  const auto m = awquad_run({"merge", (dir / "s0").string(), (dir / "s1").string(), "--out",
                             (dir / "merged").string(), "--no-plots", "-q"});
  ASSERT_EQ(m.status, 0) << m.err;
  const std::string md = read(dir / "all" / "table.md");
  EXPECT_NE(md.find("**Primary metric (declared before the run): arrival"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| A | against | B | seed 3 | seed 4 | pooled |"), std::string::npos) << md;
  EXPECT_EQ(read(dir / "merged" / "table.md"), md);
  EXPECT_EQ(read(dir / "merged" / "summary.json"), read(dir / "all" / "summary.json"));
  const auto records = csv_records(read(dir / "all" / "results.csv"));
  ASSERT_EQ(records.size(), 1u + 2u * 2u * 3u);
  const auto header = split_csv_line(records[0]);
  EXPECT_EQ(header[1], "course.seed");
  EXPECT_EQ(header[2], "course.layout");
  for (const char* c :
       {"convergence_time_s", "tracking_error_m", "saturated_time_s", "rotor_energy_J"})
    EXPECT_NE(std::find(header.begin(), header.end(), c), header.end()) << c;
  fs::remove_all(dir);
}

TEST(CourseCommand, BadOptionsExitWithStatus2) {
  ASSERT_STRNE(AWQUAD_BIN, "") << "built without the awquad binary";
  const fs::path dir = temp_dir("errors");
  const std::vector<std::vector<std::string>> bad = {
      {"--count", "0"},
      {"--count", "abc"},
      {"--family", "swamp"},
      {"--family", "x\"|<script>\n"},
      {"--gap", "-1"},
      {"--density", "99"},
      {"--stall-window", "0"},
      {"--ground-z", "2.0"},  // above the start (z down)
      {"--shard", "2/2"},
      {"--cases", "9"},
      {"--progress", "sometimes"},
      {"--set", "course.layout_count=3"},
      {"--no-such-option"},
      {"--seeds", "5:3"},
      {"--seeds", "7"},
      {"--seeds", "1:2000"},
      {"--seeds", "1:2", "--seed", "4"},
      {"--primary", "speed"},
      {"--stall-roam-radius", "0"},
  };
  for (const auto& extra : bad) {
    std::vector<std::string> a = {"course", "--count", "2", "--out", (dir / "out").string(), "-q"};
    a.insert(a.end(), extra.begin(), extra.end());
    const auto r = awquad_run(a, 60);
    EXPECT_EQ(r.status, 2) << extra[0] << ": " << r.err;
    EXPECT_FALSE(r.timed_out);
    EXPECT_NE(r.err.find("rror"), std::string::npos) << extra[0] << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "results.csv")) << extra[0];
  }
  fs::remove_all(dir);
}

TEST(CoursePlots, SuccessRatePerCaseWithItsWilsonIntervalNotOverTheLayoutIndex) {
  const std::string csv =
      "sample,course.layout,case,outcome,arrival_time_s,distance_at_arrival_m,saturated_percent\n"
      "0,0,A,arrived,8,9,10\n"
      "0,0,b_x,collision,,,50\n"
      "1,1,A,arrived,10,11,20\n"
      "1,1,b_x,arrived,9,10,30\n"
      "2,2,A,stalled,,,0\n"
      "2,2,b_x,arrived,12,14,40\n"
      "3,3,A,arrived,7,8,30\n"
      "3,3,b_x,flipped,,,80\n";
  SweepLayout l;
  l.name = "course_forest";
  l.params = {parse_param("course.layout=0:1:3")};
  l.case_names = {"A", "b_x"};
  ASSERT_TRUE(is_course_layout(l));
  EXPECT_EQ(plot_files(l), (std::vector<std::string>{"success_by_case.png", "outcomes_by_case.png"}));
  const CourseSummary s = summarize_course(csv);
  const std::string gp = course_plot_script(l, s);
  // A point with its error bar per case, the interval named, the numbers those of the summary.
  EXPECT_NE(gp.find("with yerrorbars"), std::string::npos);
  EXPECT_NE(gp.find("95 % Wilson score interval"), std::string::npos);
  EXPECT_NE(gp.find(fmt::format("\n1 75 {:.6g} {:.6g} 4 3\n", 100 * s.cases[0].success_ci.lo,
                                100 * s.cases[0].success_ci.hi)),
            std::string::npos)
      << gp;
  EXPECT_NE(gp.find("\n2 50 "), std::string::npos);
  EXPECT_NE(gp.find("cases[2] = 'b_x'"), std::string::npos);
  EXPECT_NE(gp.find("set xtics (cases[1] 1, cases[2] 2)"), std::string::npos);
  EXPECT_NE(gp.find("set xtics scale 0 noenhanced"), std::string::npos);
  // Outcome shares as stacked bars; an outcome no run had (diverged, timeout) is left out.
  EXPECT_NE(gp.find("title 'collision'"), std::string::npos);
  EXPECT_EQ(gp.find("title 'timeout'"), std::string::npos);
  // Not the layout index on the x axis.
  EXPECT_EQ(gp.find("course.layout"), std::string::npos);
  EXPECT_EQ(gp.find("every ncases"), std::string::npos);
  // Any other sweep keeps its plots over the parameter.
  l.random = true;
  EXPECT_FALSE(is_course_layout(l));
  l.random = false;
  l.params = {parse_param("wind.magnitude=0:1:2")};
  EXPECT_FALSE(is_course_layout(l));

  // make_plots on a course directory writes that script from its results.csv.
  const fs::path dir = temp_dir("plots");
  fs::create_directories(dir);
  std::ofstream(dir / "results.csv", std::ios::binary) << csv;
  l.params = {parse_param("course.layout=0:1:3")};
  make_plots(dir.string(), l);
  EXPECT_EQ(read(dir / "plots.gp"), gp);
  fs::remove_all(dir);
}
