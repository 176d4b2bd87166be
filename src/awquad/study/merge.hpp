#pragma once
/// @file Merging the shards of a sweep (`awquad merge`) into the unsharded result.
#include <string>
#include <string_view>
#include <vector>

#include "awquad/study/sweep.hpp"

namespace awquad::study {

struct MergedSweep {
  StudyDefinition definition;      ///< as recorded by the shards (cases resolved)
  std::string header;              ///< results.csv header line
  std::vector<std::string> rows;   ///< every row, sorted by (sample, case)
  std::string sweep_toml;          ///< the unsharded sweep.toml (shard 0/1)
  std::string scenario_toml;       ///< the shards' common scenario.toml
};

/// The checksum of a shard's results.csv, written as [shard] results_hash in its sweep.toml
/// (shards only: count > 1) and checked by merge_shards: "fnv1a64:" + 16 hex digits. It catches
/// a file changed after the sweep, not a forger who also rewrites the hash.
std::string shard_results_hash(std::string_view results_csv);

/// Reads the shard directories (each holding results.csv, sweep.toml, scenario.toml written
/// by `awquad sweep --shard I/N`), checks that they are the complete set of one sweep, and
/// returns the merged result, byte-identical to the unsharded run's. Throws InputError naming
/// the directory and the problem: a missing file, a different sweep definition, a shard count
/// that differs, a shard given twice, a missing shard, a row count that does not match, a
/// results.csv whose checksum is not its results_hash, and a row (naming file, line and
/// column) whose parameter values are not those of its sample index in the plan, whose
/// outcome is not a known one or whose numbers are not finite.
MergedSweep merge_shards(const std::vector<std::string>& dirs);

}  // namespace awquad::study
