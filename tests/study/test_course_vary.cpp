// A course over a family of vehicles, [course.vary] (sim/vary.hpp, docs/course.md): the draws
// (reproducible, within their bounds, with the moments of their distribution, independent of
// the other entries), the payload's closed forms, the input checks (key and range named), a
// written scenario that draws again, and a course with trials (the same vehicle for every case
// of a (layout, trial), the same rows for any -j, the summary pairing by (layout, trial)).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/random.hpp"
#include "awquad/sim/vary.hpp"
#include "awquad/study/course.hpp"
#include "awquad/study/sweep.hpp"
#include "awquad/study/table.hpp"
#include "support/files.hpp"
#include "support/session.hpp"

#ifndef AWQUAD_BIN
#define AWQUAD_BIN ""
#endif

using namespace awquad;
using namespace awquad::study;

namespace {

std::vector<io::Override> ov(const std::vector<std::string>& sets) {
  std::vector<io::Override> o;
  for (const auto& s : sets) o.push_back(io::parse_override(s));
  return o;
}

const std::vector<std::string> kCourse = {"obstacles=[]", "course.enabled=true"};

sim::Scenario with(std::vector<std::string> sets) {
  sets.insert(sets.begin(), kCourse.begin(), kCourse.end());
  return io::paper_scenario(ov(sets));
}

std::string error_of(std::vector<std::string> sets) {
  try {
    (void)with(std::move(sets));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kMass = "course.vary.mass={dist=\"uniform\", low=0.9, high=1.1, relative=true}";
const char* kWmax = "course.vary.w_max={dist=\"normal\", mean=600, std=20, low=570, high=640}";

}  // namespace

TEST(VaryDraws, ReproducibleWithinBoundsAndIndependentOfTheOtherEntries) {
  const double m0 = sim::Scenario{}.vehicle.mass_kg;
  std::set<double> masses;
  for (int layout = 0; layout < 20; ++layout)
    for (int trial = 0; trial < 3; ++trial) {
      const std::vector<std::string> at = {fmt::format("course.layout={}", layout),
                                           "course.vary.trials=3",
                                           fmt::format("course.trial={}", trial), kMass};
      const sim::Scenario a = with(at);
      ASSERT_TRUE(a.vary_applied);
      EXPECT_GE(a.vehicle.mass_kg, 0.9 * m0);
      EXPECT_LE(a.vehicle.mass_kg, 1.1 * m0);
      EXPECT_EQ(a.vehicle.mass_kg, with(at).vehicle.mass_kg) << "a draw is reproducible";
      // Another entry beside it does not change this one's draw.
      std::vector<std::string> both = at;
      both.push_back(kWmax);
      const sim::Scenario b = with(both);
      EXPECT_EQ(b.vehicle.mass_kg, a.vehicle.mass_kg);
      EXPECT_GE(b.vehicle.rotor_speed_max, 570.0);
      EXPECT_LE(b.vehicle.rotor_speed_max, 640.0);
      EXPECT_EQ(a.vehicle.rotor_speed_max, sim::Scenario{}.vehicle.rotor_speed_max);
      masses.insert(a.vehicle.mass_kg);
    }
  EXPECT_EQ(masses.size(), 60u) << "every (layout, trial) its own vehicle";
  // Another course seed, other vehicles.
  EXPECT_NE(with({"course.seed=2", kMass}).vehicle.mass_kg, with({kMass}).vehicle.mass_kg);
}

// The moments of the distributions, from many draws (seeds item_seed(1, i)): uniform [a, b]
// has mean (a + b)/2 and variance (b - a)^2/12; a normal truncated symmetrically to mean +- 1
// std has the mean and variance 1 - 2 phi(1) / (2 Phi(1) - 1) = 0.2911 std^2.
TEST(VaryDraws, MomentsOfTheUniformAndTheTruncatedNormal) {
  sim::VaryDistribution u;
  u.low = 2.0;
  u.high = 5.0;
  sim::VaryDistribution n;
  n.dist = sim::VaryDist::Normal;
  n.mean = 10.0;
  n.std_dev = 2.0;
  n.low = 8.0;
  n.high = 12.0;
  const int N = 40000;
  double su = 0, su2 = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < N; ++i) {
    const double x = sim::draw_vary(u, item_seed(1, i)), y = sim::draw_vary(n, item_seed(1, i));
    ASSERT_GE(x, 2.0);
    ASSERT_LE(x, 5.0);
    ASSERT_GE(y, 8.0);
    ASSERT_LE(y, 12.0);
    su += x, su2 += x * x, sn += y, sn2 += y * y;
  }
  const double mu = su / N, vu = su2 / N - mu * mu, mn = sn / N, vn = sn2 / N - mn * mn;
  EXPECT_NEAR(mu, 3.5, 0.02);
  EXPECT_NEAR(vu, 9.0 / 12.0, 0.02);
  EXPECT_NEAR(mn, 10.0, 0.02);
  const double phi1 = std::exp(-0.5) / std::sqrt(2.0 * M_PI),
               Phi1 = 0.5 * std::erfc(-1.0 / std::sqrt(2.0));
  EXPECT_NEAR(vn, 4.0 * (1.0 - 2.0 * phi1 / (2.0 * Phi1 - 1.0)), 0.02);
}

// A payload m_p at (x, y, 0): mass m + m_p, centre of mass moved by m_p r / (m + m_p) (the
// rotors by minus that), inertia + mu (y^2, x^2, x^2 + y^2) with mu = m m_p / (m + m_p).
TEST(VaryPayload, MassInertiaAndCentreOfMassInClosedForm) {
  const sim::Scenario nominal = with({});
  const sim::Scenario s = with({"course.vary.payload_mass={low=0.2, high=0.2}",
                                "course.vary.payload_x={low=0.05, high=0.05}",
                                "course.vary.payload_y={low=-0.02, high=-0.02}"});
  const double m = nominal.vehicle.mass_kg, mp = 0.2, x = 0.05, y = -0.02, mu = m * mp / (m + mp);
  EXPECT_DOUBLE_EQ(s.vehicle.mass_kg, m + mp);
  const Vec3 I0 = nominal.vehicle.inertia_diag;
  EXPECT_NEAR(s.vehicle.inertia_diag.x(), I0.x() + mu * y * y, 1e-15);
  EXPECT_NEAR(s.vehicle.inertia_diag.y(), I0.y() + mu * x * x, 1e-15);
  EXPECT_NEAR(s.vehicle.inertia_diag.z(), I0.z() + mu * (x * x + y * y), 1e-15);
  const auto r0 = nominal.vehicle.rotor_layout();
  const auto r1 = s.vehicle.rotor_layout();
  for (std::size_t i = 0; i < r0.size(); ++i) {
    EXPECT_NEAR(r1[i].position_B.x(), r0[i].position_B.x() - mp * x / (m + mp), 1e-15);
    EXPECT_NEAR(r1[i].position_B.y(), r0[i].position_B.y() - mp * y / (m + mp), 1e-15);
    EXPECT_EQ(r1[i].spin, r0[i].spin);
  }
}

TEST(VaryInput, ABadEntryNamesItsKeyAndTheRange) {
  const auto has = [](const std::string& msg, const std::string& part) {
    return msg.find(part) != std::string::npos;
  };
  // The draws must stay in the parameter's range: vehicle.mass in [0.001, 10000].
  std::string e = error_of({"course.vary.mass={low=-1, high=2}"});
  EXPECT_TRUE(has(e, "course.vary.mass.low = -1")) << e;
  EXPECT_TRUE(has(e, "[0.001, 10000]")) << e;
  e = error_of({"course.vary.mass={low=1.2, high=1.1, relative=true}"});
  EXPECT_TRUE(has(e, "course.vary.mass.low = 1.2: expected low <= high = 1.1")) << e;
  e = error_of({"course.vary.mass={dist=\"gauss\", low=1, high=2}"});
  EXPECT_TRUE(has(e, "course.vary.mass.dist")) << e;
  EXPECT_TRUE(has(e, "\"uniform\", \"normal\"")) << e;
  e = error_of({"course.vary.mas={low=1, high=2}"});
  EXPECT_TRUE(has(e, "unknown key \"course.vary.mas\"")) << e;
  EXPECT_TRUE(has(e, "did you mean")) << e;
  e = error_of({"course.vary.mass={low=1, hgh=2}"});
  EXPECT_TRUE(has(e, "course.vary.mass.hgh")) << e;
  e = error_of({"course.vary.w_max={dist=\"normal\", mean=600, std=0, low=500, high=700}"});
  EXPECT_TRUE(has(e, "course.vary.w_max.std = 0: expected a value > 0")) << e;
  e = error_of({"course.vary.w_max={dist=\"normal\", mean=600, std=1, low=650, high=700}"});
  EXPECT_TRUE(has(e, "course.vary.w_max.low = 650, high = 700: the truncation interval holds"))
      << e;
  e = error_of({"course.vary.w_max={dist=\"uniform\", mean=600, low=500, high=700}"});
  EXPECT_TRUE(has(e, "course.vary.w_max.mean: not a key of dist = \"uniform\"")) << e;
  e = error_of({"course.vary.inertia={low=0.9, high=1.1}"});
  EXPECT_TRUE(has(e, "course.vary.inertia.relative = false: expected relative = true")) << e;
  e = error_of({"course.vary.payload_mass={low=0, high=1, relative=true}"});
  EXPECT_TRUE(has(e, "course.vary.payload_mass.relative = true: expected relative = false")) << e;
  e = error_of({"course.vary.payload_x={low=0, high=0.1}"});
  EXPECT_TRUE(has(e, "course.vary.payload_x: a payload offset without a payload")) << e;
  e = error_of({"course.vary.mass={low=1}"});
  EXPECT_TRUE(has(e, "course.vary.mass: expected both low and high")) << e;
  e = error_of({"course.vary.mass={low=1, high=1e400}"});
  EXPECT_FALSE(e.empty());
  e = error_of({"course.trial=2", kMass});
  EXPECT_TRUE(has(e, "course.trial = 2: expected a trial in 0 .. course.vary.trials - 1 = 0")) << e;
  e = error_of({"course.vary.trials=0"});
  EXPECT_TRUE(has(e, "course.vary.trials = 0: expected a value in [1, 10000]")) << e;
  e = error_of({"course.vary.trials=3"});
  EXPECT_TRUE(has(e, "course.vary.trials = 3: expected an entry in [course.vary] to draw")) << e;
  e = error_of({"course.vary.rotor_tau={low=0, high=20}"});
  EXPECT_TRUE(has(e, "course.vary.rotor_tau.high = 20: gives rotor.time_constant = 20")) << e;
  EXPECT_TRUE(has(e, "[0, 10]")) << e;
  // A valid one reads.
  EXPECT_EQ(error_of({kMass, kWmax, "course.vary.rotor_tau={low=0.01, high=0.03}"}), "");
}

TEST(VaryScenario, AWrittenScenarioKeepsTheScenariosVehicleAndDrawsAgain) {
  const sim::Scenario a =
      with({"course.layout=4", kMass, "course.vary.inertia={low=0.8, high=1.2, relative=true}"});
  ASSERT_TRUE(a.vary_applied);
  const std::string text = io::write_scenario(a);
  EXPECT_NE(text.find("[course.vary.mass]"), std::string::npos) << text;
  EXPECT_NE(text.find("mass = 1.01"), std::string::npos) << "the nominal vehicle is written";
  const sim::Scenario b = io::read_scenario(text, "written");
  EXPECT_EQ(b.vehicle.mass_kg, a.vehicle.mass_kg) << "drawn once, not twice";
  EXPECT_EQ(b.vehicle.inertia_diag, a.vehicle.inertia_diag);
  EXPECT_EQ(io::write_scenario(b), text);
  // Without [course.vary] the written scenario has neither the table nor course.trial.
  const std::string plain = io::write_scenario(with({}));
  EXPECT_EQ(plain.find("vary"), std::string::npos);
  EXPECT_EQ(plain.find("trial"), std::string::npos);
}

// A course with 2 trials per layout: each case of one (layout, trial) flies the same vehicle,
// the rows are the same on 1 and 2 threads, and the summary pairs the cases on (layout, trial).
TEST(CourseVary, EveryCaseOfALayoutTrialFliesTheSameVehicleForAnyJobs) {
  CourseOptions o;
  o.count = 2;
  o.trials = 2;
  o.sets = {"simulation.duration=0.3", kMass,
            "course.vary.rotor_tau={dist=\"normal\", mean=0.02, std=0.005, low=0.01, high=0.03}"};
  const StudyDefinition d = course_definition(o);
  EXPECT_EQ(d.params, (std::vector<std::string>{"course.layout=0:1:1", "course.trial=0:1:1"}));
  EXPECT_TRUE(is_course(d));
  const Sweep sw(d, 1);
  RunSettings r1, r2;
  r1.jobs = 1;
  r2.jobs = 2;
  const std::vector<std::string> rows = run_sweep(sw, r1);
  EXPECT_EQ(run_sweep(sw, r2), rows);
  ASSERT_EQ(rows.size(), 2u * 2u * 3u);
  const std::vector<std::string> header =
      split_csv_line(sw.csv_header().substr(0, sw.csv_header().size() - 1));
  const auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c_layout = col("course.layout"), c_trial = col("course.trial"),
                    c_mass = col("vary.mass"), c_tau = col("vary.rotor_tau");
  EXPECT_EQ(header.back(), "vary.rotor_tau");
  std::map<std::string, std::pair<std::string, std::string>> vehicle;
  std::set<std::string> masses;
  for (const std::string& line : rows) {
    const auto f = split_csv_line(line.substr(0, line.size() - 1));
    const std::string key = f[c_layout] + "/" + f[c_trial];
    const auto drawn = std::make_pair(f[c_mass], f[c_tau]);
    const auto [it, fresh] = vehicle.emplace(key, drawn);
    EXPECT_EQ(it->second, drawn) << "every case of " << key << " flies the same vehicle";
    masses.insert(f[c_mass]);
    // The drawn value is the one the scenario of that (layout, trial) reads.
    if (fresh) {
      const sim::Scenario sc = with({"course.layout=" + f[c_layout], "course.vary.trials=2",
                                     "course.trial=" + f[c_trial], kMass});
      EXPECT_EQ(fmt::format("{}", sc.vehicle.mass_kg), f[c_mass]);
    }
  }
  EXPECT_EQ(vehicle.size(), 4u);
  EXPECT_EQ(masses.size(), 4u);
  std::string csv = sw.csv_header();
  for (const auto& r : rows) csv += r;
  const CourseSummary s = summarize_course(csv);
  EXPECT_EQ(s.layouts, 4u) << "the pairing unit is (layout, trial)";
  EXPECT_TRUE(s.trials);
  ASSERT_FALSE(s.pairs.empty());
  EXPECT_EQ(s.pairs[0].layouts, 4u);
  EXPECT_NE(course_table_md(s, d).find("4 (layout, trial) pair(s)"), std::string::npos);
}

// Without [course.vary] a course has no trial parameter and no vary columns.
TEST(CourseVary, OffByDefault) {
  CourseOptions o;
  o.count = 3;
  const StudyDefinition d = course_definition(o);
  EXPECT_EQ(d.params, (std::vector<std::string>{"course.layout=0:1:2"}));
  const Sweep sw(d, 1);
  EXPECT_TRUE(sw.vary_columns().empty());
  EXPECT_EQ(sw.csv_header().find("vary"), std::string::npos);
  EXPECT_EQ(sw.csv_header().find("trial"), std::string::npos);
}

// The command line: -j 1 and two shards merged by `awquad merge` give the same files (the
// vary.<key> columns pass the merge's column check).
TEST(CourseVary, CommandLineShardsMergeToTheSameFiles) {
  ASSERT_STRNE(AWQUAD_BIN, "") << "built without the awquad binary";
  namespace fs = std::filesystem;
  const fs::path dir = awquad::test::fresh_temp_path("test_course_vary", "shards");
  fs::create_directories(dir);
  const auto run = [&](std::vector<std::string> args) {
    args.insert(args.begin(), AWQUAD_BIN);
    const auto r = awquad::test::run_in_session(args, 120);
    EXPECT_EQ(r.status, 0) << r.err;
  };
  const std::vector<std::string> base = {"course",   "--count", "3",
                                         "--trials", "2",       "--cases",
                                         "1,3",      "--set",   "simulation.duration=0.5",
                                         "--set",    kMass,     "--no-plots",
                                         "-q"};
  const auto course = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    a.push_back("--out");
    a.push_back((dir / out).string());
    run(a);
  };
  course("j1", {"-j", "1"});
  course("s0", {"-j", "2", "--shard", "0/2"});
  course("s1", {"-j", "1", "--shard", "1/2"});
  run({"merge", (dir / "s0").string(), (dir / "s1").string(), "--out", (dir / "m").string(),
       "--no-plots", "-q"});
  for (const char* f : {"results.csv", "table.md", "table.csv", "summary.json", "sweep.toml"}) {
    const std::string want = awquad::test::read_text(dir / "j1" / f);
    ASSERT_FALSE(want.empty()) << f;
    EXPECT_EQ(awquad::test::read_text(dir / "m" / f), want) << f;
  }
  EXPECT_NE(awquad::test::read_text(dir / "j1" / "results.csv").find(",vary.mass\n"),
            std::string::npos);
  fs::remove_all(dir);
}
