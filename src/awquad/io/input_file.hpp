#pragma once
/// @file Reading a user's input file (scenario, study, sweep.toml, results.csv, a run's
/// table.csv and traces): only a readable regular file, never more than a size limit.
///
/// A directory, a device (/dev/zero), a FIFO or a /proc file that cannot be read is refused
/// with an InputError naming the path, before anything is read; a file over the limit is
/// refused from its size, without reading it (and, for files whose size is not known in
/// advance, as soon as the limit is passed while reading).
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace awquad::io {

/// Size limit of the text inputs people write: scenario and study files, sweep.toml (64 MiB).
inline constexpr std::uint64_t kMaxTextInputBytes = std::uint64_t{64} << 20;

/// The whole file. `what` names it in messages ("scenario file"). Throws InputError when the
/// path is not a readable regular file or holds more than max_bytes bytes.
std::string read_input_file(const std::string& path, std::string_view what,
                            std::uint64_t max_bytes = kMaxTextInputBytes);

/// read_input_file, or std::nullopt when nothing is at `path` (also a link to nothing). Anything
/// else that is not a readable regular file within max_bytes is refused as read_input_file does.
std::optional<std::string> read_input_file_if_present(const std::string& path,
                                                      std::string_view what,
                                                      std::uint64_t max_bytes = kMaxTextInputBytes);

}  // namespace awquad::io
