#pragma once
/// @file The obstacle-course benchmark (`awquad course`, docs/course.md): every layout of a
/// seeded course (or of several seeds, --seeds A:B) x every selected case of a scenario, run as
/// a sweep over `course.layout` (and `course.seed`), so threads, --shard, --resume and merge
/// are the sweep's; summarised per case (success rate with a Wilson interval, outcome rates,
/// retention of the reference's successes, medians of the continuous metrics over the
/// arrivals) and per comparison on the same layouts (each scheme against the unsaturated
/// reference and against `none`): the success difference with an exact interval, McNemar's
/// exact p-value, Wilcoxon's signed-rank test and a bootstrap interval of the median paired
/// difference of the continuous metrics, Holm-adjusted over the comparisons of a table
/// (study/stats.hpp). With several seeds, each seed and the pooled result side by side for the
/// primary metric declared before the run.
///
/// The summary is a function of results.csv (and the definition's declared primary metric)
/// alone (summarize_course), so a merged set of shards gives the same tables as an unsharded
/// run, byte for byte.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "awquad/study/stats.hpp"
#include "awquad/study/sweep.hpp"

namespace awquad::study {

/// The metric a course's conclusion rests on, declared before the run (`--primary`).
enum class PrimaryMetric {
  Success,      ///< success rate (outcome arrived)
  Arrival,      ///< arrival_time_s, on the layouts both cases arrive
  Convergence,  ///< convergence_time_s (the last approach: convergence radius -> arrival)
  Tracking,     ///< tracking_error_m
  Energy,       ///< rotor_energy_J
};
/// "success", "arrival", "convergence", "tracking", "energy".
const char* primary_name(PrimaryMetric p);
/// Parses a primary metric's name; throws InputError naming `what` and the names.
PrimaryMetric parse_primary(const std::string& what, const std::string& name);

/// The options of `awquad course` that shape the sweep.
struct CourseOptions {
  std::string scenario;               ///< scenario file; empty: the built-in paper scenario
  std::uint64_t count = 200;          ///< layouts 0 .. count-1
  std::uint64_t seed = 1;             ///< course.seed
  /// --seeds A:B: the seeds A .. B (inclusive), every layout of each (a sweep over course.seed
  /// and course.layout); unset: the one seed `seed`.
  std::optional<std::pair<std::uint64_t, std::uint64_t>> seeds;
  PrimaryMetric primary = PrimaryMetric::Success;  ///< --primary
  std::string family = "forest";      ///< course.family
  std::optional<double> density_per_m2, gap_m;  ///< course.density, course.gap (difficulty)
  bool keep_obstacles = false;        ///< keep the scenario's own obstacles (default: removed)
  bool ground = true;                 ///< ground.enabled
  std::optional<double> ground_z_m;   ///< ground.z; default: the floor of the course's band
  bool stall = true;                  ///< stall.enabled
  std::optional<double> stall_window_s, stall_min_progress_m, stall_roam_radius_m;
  /// --trials K: trials (vehicle draws of [course.vary]) per layout, course.vary.trials; unset:
  /// the scenario's (1 without [course.vary]).
  std::optional<int> trials;
  std::vector<std::string> sets;      ///< the user's --set, applied after the course's own
  std::vector<std::string> cases;     ///< --cases
};

/// Parses --seeds "A:B" (A <= B, at most 1000 seeds); throws InputError.
std::pair<std::uint64_t, std::uint64_t> parse_seed_range(const std::string& text);

/// The sweep of a course: name "course_<family>", sets (obstacles=[] unless keep_obstacles,
/// course.enabled/family/seed/density/gap, simulation.stop_at_arrival, ground, stall, then
/// the user's), params = ["course.layout=0:1:<count-1>"] (with --seeds, ["course.seed=A:1:B",
/// "course.layout=0:1:<count-1>"] and no course.seed set; with K > 1 trials, course.vary.trials
/// = K and "course.trial=0:1:<K-1>" last, so the trials of a layout are adjacent samples).
/// The description ends with
/// "; primary metric: <name>" (course_primary reads it back, from sweep.toml too). Reads the
/// scenario once (with the sets) for the default ground height: max(start z, goal z) +
/// course.band_margin, the floor the course's pillars stand on. Throws InputError.
StudyDefinition course_definition(const CourseOptions& opt);

/// The primary metric a course's definition declares (its description); success if none.
PrimaryMetric course_primary(const StudyDefinition& def);

/// True for a sweep over course layouts alone: --params course.layout, optionally after
/// course.seed and before course.trial: its outputs get the course tables (write_course_files).
bool is_course(const StudyDefinition& def);

/// z_{0.975} of the standard normal distribution: two-sided 95 % intervals.
inline constexpr double kZ95 = 1.959963984540054;

using stats::Interval;
using stats::mcnemar_exact_p;
using stats::median;

/// Wilson score interval of a binomial proportion k/n (n > 0):
///   (p + z^2/(2n) -+ z sqrt(p(1-p)/n + z^2/(4n^2))) / (1 + z^2/n), p = k/n.
Interval wilson_interval(std::size_t k, std::size_t n, double z = kZ95);

/// Newcombe's interval (1998, method 10) for the difference p_a - p_b of two proportions
/// measured on the same n items: both, a_only, b_only, neither are the counts of the 2x2
/// table (n = their sum > 0); Wilson intervals [l, u] of p_a and p_b and the phi coefficient
/// phi = (both neither - a_only b_only) /
/// sqrt((both+a_only)(b_only+neither)(both+b_only)(a_only+neither)) (0 when a margin is empty) give
///   lo = d - sqrt((p_a-l_a)^2 - 2 phi (p_a-l_a)(u_b-p_b) + (u_b-p_b)^2),
///   hi = d + sqrt((u_a-p_a)^2 - 2 phi (u_a-p_a)(p_b-l_b) + (p_b-l_b)^2).
/// (Asymptotic: with no discordant pair it can be far narrower than the data allow; the course
/// tables use stats::paired_difference_exact.)
Interval paired_difference_interval(std::size_t both, std::size_t a_only, std::size_t b_only,
                                    std::size_t neither, double z = kZ95);

/// The outcomes a course counts, in table order.
const std::vector<std::string>& course_outcomes();

/// A continuous per-run metric of results.csv the course summarises (docs/course.md).
struct CourseMetric {
  const char* key;     ///< "arrival", ...: the --primary name
  const char* column;  ///< results.csv column
  const char* label;   ///< in the tables
  const char* unit;
};
/// arrival (arrival_time_s), convergence (convergence_time_s), tracking (tracking_error_m),
/// energy (rotor_energy_J), saturated_time (saturated_time_s), in table order.
const std::vector<CourseMetric>& course_metrics();

/// The bootstrap of the median paired differences: resamples and the base seed of
/// stats::bootstrap_median_ci (each comparison and metric draws from item_seed(base, index)).
inline constexpr std::size_t kBootstrapResamples = 2000;
inline constexpr std::uint64_t kBootstrapSeed = 20240607;

struct CaseSummary {
  std::string name;
  std::size_t runs = 0;
  std::vector<std::size_t> outcome_counts;  ///< per course_outcomes()
  std::size_t successes = 0;                ///< outcome arrived (arrived, no fault after)
  Interval success_ci;                      ///< Wilson 95 %
  std::optional<double> median_distance_m;  ///< of the arrivals: distance_at_arrival_m
  std::optional<double> median_time_s;      ///< of the arrivals: arrival_time_s
  double mean_saturated_percent = 0.0;      ///< mean over the runs of saturated_percent
  /// Per course_metrics(): the median over the arrivals (unset: no arrival, or the column is
  /// not in results.csv or empty for them).
  std::vector<std::optional<double>> median_metric;
  /// Retention: of the layouts the reference case solves, the share this case solves too
  /// (k of n, Clopper-Pearson 95 %); unset without a reference.
  std::optional<std::size_t> retained, reference_successes;
  std::optional<Interval> retention_ci;
  double rate(std::size_t outcome) const;
};

/// A continuous metric compared on the layouts where both cases arrived: d = A - B per layout.
struct MetricComparison {
  std::size_t metric = 0;  ///< index into course_metrics()
  std::size_t pairs = 0;   ///< layouts where both arrived (and both values are given)
  std::optional<double> median_difference;  ///< median of d
  std::optional<Interval> ci;               ///< percentile bootstrap 95 % of the median of d
  stats::WilcoxonResult wilcoxon;           ///< signed-rank test of d
  double p_holm = 1.0;  ///< Wilcoxon p, Holm-adjusted over the comparisons of the table
};

struct PairedComparison {
  std::string a, b;     ///< case names: A the scheme, B the reference or none (or a before b)
  std::string against;  ///< "reference", "none", or "" (every pair: no reference or none case)
  std::size_t layouts = 0, both = 0, a_only = 0, b_only = 0, neither = 0;
  double difference = 0.0;  ///< success rate of a minus that of b on these layouts
  Interval ci;              ///< stats::paired_difference_exact (95 %)
  Interval discordance_ci;  ///< Clopper-Pearson 95 % of (a_only + b_only) / layouts
  double mcnemar_p = 1.0;   ///< mcnemar_exact_p(a_only, b_only)
  double mcnemar_p_holm = 1.0;            ///< Holm-adjusted over the comparisons of the table
  std::vector<MetricComparison> metrics;  ///< arrival, convergence, and the primary if continuous
};

struct CourseSummary {
  PrimaryMetric primary = PrimaryMetric::Success;
  std::size_t layouts = 0;               ///< distinct (seed, layout, trial) in the results
  bool trials = false;                   ///< the results have a course.trial column
  std::optional<std::string> reference;  ///< the first case without saturation (saturation = 0)
  std::optional<std::string> none;       ///< the first saturated case with antiwindup none
  std::vector<CaseSummary> cases;        ///< in the order the cases first appear
  std::vector<PairedComparison> pairs;   ///< see PairedComparison::against
  /// With a course.seed column holding several seeds: the summary of each seed alone (pooled
  /// above), in seed order.
  std::vector<std::pair<std::string, CourseSummary>> per_seed;
};

/// The summary of a results.csv text (a course's sweep: columns course.layout (or sample),
/// case, outcome, arrival_time_s, distance_at_arrival_m, saturated_percent; optional:
/// course.seed, saturation, awc, antiwindup and the columns of course_metrics()). Throws
/// InputError naming a missing column or a line that does not parse.
CourseSummary summarize_course(std::string_view results_csv,
                               PrimaryMetric primary = PrimaryMetric::Success);

/// table.md (a Markdown page: the per-case table, the paired comparisons, the continuous
/// metrics, the replication table), table.csv (one row per case) and summary.json; every user
/// string through its format's escaping.
std::string course_table_md(const CourseSummary& s, const StudyDefinition& def);
std::string course_table_csv(const CourseSummary& s);
std::string course_summary_json(const CourseSummary& s, const StudyDefinition& def);

/// Writes table.md, table.csv and summary.json of results.csv text `csv` into dir (the primary
/// metric from course_primary(def)).
void write_course_files(const std::string& dir, std::string_view csv, const StudyDefinition& def);

}  // namespace awquad::study
