#pragma once
/// @file Where awquad finds its run-time data files (plotly.min.js, the shipped scenarios and
/// studies).
#include <string>

namespace awquad::io {

/// The directory of the running executable (/proc/self/exe); "" if unknown.
std::string executable_dir();

/// awquad's run-time data (plotly.min.js, the shipped scenarios and studies): $AWQUAD_DATA_DIR
/// when set, else `share/awquad` beside the executable's directory, i.e. PREFIX/share/awquad
/// for PREFIX/bin/awquad after `cmake --install` (the build tree mirrors it). No build path
/// is compiled in.
std::string data_dir();

}  // namespace awquad::io
