#pragma once
/// @file Parameter sweeps: a study definition, its validated sample plan, the parallel runs,
/// and the results table (docs/scaling.md).
///
/// Determinism: every row depends only on (definition, sample, case). Rows are computed in
/// any order on any number of threads or machines, then sorted by (sample, case); doubles
/// are printed in shortest round-trip form, so results.csv is identical byte for byte
/// whatever --jobs and --shard are.
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "awquad/io/scenario_file.hpp"
#include "awquad/sim/closed_loop.hpp"
#include "awquad/study/param.hpp"

namespace awquad::study {

/// What to sweep: the contents of a study file's [study] table, or the sweep command line.
struct StudyDefinition {
  std::string name = "sweep";
  std::string description;
  std::string scenario;               ///< scenario file; empty: the built-in paper scenario
  std::vector<std::string> sets;      ///< KEY=VALUE overrides applied to every sample
  std::vector<std::string> params;    ///< KEY=SPEC swept parameters (param.hpp)
  std::vector<std::string> cases;     ///< case names or 1-based indices; empty: every case
  std::uint64_t random = 0;           ///< N > 0: N random samples instead of a grid
  std::uint64_t seed = 1;             ///< random sweeps: the std::mt19937_64 seed
  /// A study file's params entry -> its "file:line:column" (read_study_file), so that a
  /// message about the entry names where it is; empty for command-line --params.
  std::map<std::string, std::string> param_origins;
};

/// Reads a study file: a [study] table with the keys of StudyDefinition (name, description,
/// scenario, sets, params, cases, random, seed); `scenario` is relative to the study file.
/// [record] and [shard] tables (written by awquad sweep into sweep.toml) are ignored, so a
/// sweep.toml is itself a study file. Throws InputError (file:line:column: key: ...).
StudyDefinition read_study_file(const std::string& path);

/// Command-line parameters added to a study's: a --param whose key the study already sweeps
/// replaces the study's one (that is how a test shrinks a study); others are appended.
std::vector<std::string> combine_params(const std::vector<std::string>& study,
                                        const std::vector<std::string>& cli);

/// `--shard I/N`: this process runs the samples with index % N == I.
struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
};
/// Parses "I/N" (0 <= I < N); throws InputError.
Shard parse_shard(const std::string& text);

/// A validated sweep. The constructor checks everything before any run: the --set and
/// --param syntax, every key against the scenario reader (unknown keys are rejected with the
/// nearest valid key), the memory the sweep would hold (check_sweep_memory), and the scenario
/// of every sample (values in range, cross-checks).
class Sweep {
 public:
  /// jobs: threads used to validate the samples (0: all cores). Only the samples of
  /// `validate` are checked one by one (a shard validates its own samples, not the whole
  /// sweep's); the rest of the checks apply to all. Throws InputError.
  explicit Sweep(StudyDefinition def, int jobs = 0, const Shard& validate = {});

  const StudyDefinition& definition() const { return def_; }
  const std::vector<ParamSpec>& params() const { return params_; }
  const sim::Scenario& base() const { return base_; }
  /// The cases run for every sample, in output order.
  const std::vector<sim::CaseSpec>& cases() const { return cases_; }
  std::size_t sample_count() const { return plan_.size(); }
  std::vector<Value> sample_values(std::size_t i) const { return plan_.values(i); }
  /// The overrides that make sample i: the --set ones, then one per swept top-level key.
  std::vector<io::Override> sample_overrides(std::size_t i) const;
  /// The validated scenario of sample i (gains resolved). Throws InputError.
  sim::Scenario sample_scenario(std::size_t i) const;
  /// Index into a sample scenario's `cases` of output case c.
  std::size_t case_index(std::size_t c) const { return case_indices_[c]; }
  /// Describes sample i for messages: "sample 3 (wind.magnitude=1.5)".
  std::string describe_sample(std::size_t i) const;

  /// results.csv header line (with '\n').
  std::string csv_header() const;
  /// One results.csv line (with '\n'). sc: the sample's scenario, for the drawn values of a
  /// course's [course.vary] (the columns vary.<key> after the metrics; empty without sc).
  std::string csv_row(std::size_t sample, std::size_t case_index, const std::vector<Value>& values,
                      const sim::RunMetrics& m, const sim::Scenario* sc = nullptr) const;
  /// The results.csv columns of the base scenario's [course.vary] draws ("vary.<key>"), after
  /// the metric columns; empty without [course.vary] entries.
  const std::vector<std::string>& vary_columns() const { return vary_columns_; }
  /// The resolved base scenario (io::write_scenario of the scenario with the --set overrides).
  std::string base_scenario_toml() const;
  /// sweep.toml: the definition, a [record] of what the rows depend on, and the shard (of a
  /// real shard, count > 1, also the checksum of its results.csv: header and `rows`).
  std::string sweep_toml(const Shard& shard, const std::vector<std::string>& rows) const;
  /// The (sample, case) runs of a shard, in output order.
  std::size_t run_count(const Shard& shard) const;
  /// Identifies the sweep and shard (a hash of sweep_toml(shard, 0)), for its RowJournal.
  std::string journal_id(const Shard& shard) const;

 private:
  struct Group;  // one top-level override key and the parameters that write into it
  StudyDefinition def_;
  std::string scenario_text_, scenario_source_;
  std::vector<io::Override> sets_;
  sim::Scenario base_;
  std::vector<std::size_t> case_indices_;
  std::vector<std::string> vary_columns_;
  std::vector<sim::CaseSpec> cases_;
  std::vector<ParamSpec> params_;
  SamplePlan plan_ = SamplePlan::grid({});
  std::vector<std::shared_ptr<const Group>> groups_;
  bool design_gains_ = false;
};

/// Estimated bytes a sweep holds at once: every results.csv row until it is written (samples x
/// cases), and the draws of a random plan.
std::uint64_t sweep_memory_estimate(std::uint64_t samples, bool random, std::size_t params,
                                    std::size_t cases);
/// Throws InputError when sweep_memory_estimate() exceeds io::memory_budget_bytes(), naming
/// the sample and case counts, the estimate, the budget and the knobs.
void check_sweep_memory(std::uint64_t samples, bool random, std::size_t params, std::size_t cases);

class ProgressReporter;
class RowJournal;

/// How to run a sweep.
struct RunSettings {
  int jobs = 0;   ///< threads (a oneTBB task arena); 0: all cores
  Shard shard;
  ProgressReporter* progress = nullptr;  ///< ticked once per finished run
  /// When set: the runs it holds are not run again (their rows are taken from it), and every
  /// finished row is appended to it at once (a killed sweep resumes from it).
  RowJournal* journal = nullptr;
  /// When set and true (SIGINT/SIGTERM), the runs stop: run_sweep throws SweepInterrupted.
  const std::atomic<bool>* stop_requested = nullptr;
};

/// Thrown by run_sweep when a stop was requested; no row is returned.
struct SweepInterrupted : std::runtime_error {
  SweepInterrupted() : std::runtime_error("the sweep was interrupted") {}
};

/// Runs the shard's (sample, case) runs without traces and returns the results.csv lines,
/// sorted by (sample, case). Throws std::runtime_error naming the sample and case of a run
/// that failed, SweepInterrupted after a stop request.
std::vector<std::string> run_sweep(const Sweep& sweep, const RunSettings& settings);

/// The results.csv column names after the parameter columns and the case name: the case
/// flags, the outcome and every metric of sim::RunMetrics.
const std::vector<std::string>& metric_columns();

/// FNV-1a 64-bit hash of a text, as 16 hex digits.
std::string fnv1a64_hex(std::string_view text);

/// awquad's version (CMake project version), recorded in sweep.toml.
const char* awquad_version();

}  // namespace awquad::study
