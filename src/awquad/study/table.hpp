#pragma once
/// @file CSV lines for results.csv: the io escaping functions (RFC 4180 quoting only where a
/// field needs it; io/escape.hpp).
#include "awquad/io/escape.hpp"

namespace awquad::study {

using io::csv_line;
using io::csv_records;
using io::split_csv_line;

}  // namespace awquad::study
