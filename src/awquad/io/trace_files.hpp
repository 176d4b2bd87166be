#pragma once
/// @file Trace files written in chunks (docs/trace.md): CSV, and HDF5 when built with it.
///
/// A TraceSink receives rows of doubles, one per selected column (indices into
/// sim::trace_columns(), in file order), in blocks, and appends them to its file as they
/// come, so a trace never has to be held whole in memory. TraceThinner applies
/// `--trace-every N` (rows k mod N = 0, plus the last row) in front of a sink.
#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "awquad/sim/trace.hpp"

namespace awquad::io {

/// The longest text append_double writes ("-2.2250738585072014e-308" is 24).
inline constexpr std::size_t kMaxDoubleChars = 32;
/// Writes v at p exactly as fmt's "{}" does (shortest round-trip, the trace.csv number format)
/// and returns the end. p must have kMaxDoubleChars free.
char* append_double(char* p, double v);

/// Which trace formats to write (`--trace-format`).
enum class TraceFormat { Csv, Hdf5, Both };
/// "csv", "hdf5", "both"; throws InputError naming `field` otherwise.
TraceFormat parse_trace_format(const std::string& text, const char* field = "--trace-format");
bool writes_csv(TraceFormat f);
bool writes_hdf5(TraceFormat f);

/// The file name of a case's trace in each format.
inline constexpr const char* kTraceCsvName = "trace.csv";
inline constexpr const char* kTraceHdf5Name = "trace.h5";

/// Receives trace rows, row-major: rows[r * columns().size() + c] is column columns()[c].
class TraceSink {
 public:
  virtual ~TraceSink() = default;
  /// The selected columns (indices into sim::trace_columns(), increasing).
  virtual const std::vector<std::size_t>& columns() const = 0;
  /// Appends n rows. Throws OutputError.
  virtual void write_rows(const double* rows, std::size_t n) = 0;
  /// Writes what is buffered and closes the file; the rows are then complete. `scenario_toml`
  /// and `summary_json` are stored by formats that keep them (HDF5). Throws OutputError.
  virtual void close(const std::string& scenario_toml, const std::string& summary_json) = 0;
};

/// trace.csv: a header of the column names, then one line per row, numbers as append_double;
/// written through a 1 MiB buffer. The bytes equal those of trace_csv().
class CsvTraceWriter final : public TraceSink {
 public:
  CsvTraceWriter(std::string path, std::vector<std::size_t> columns);
  ~CsvTraceWriter() override;
  const std::vector<std::size_t>& columns() const override { return columns_; }
  void write_rows(const double* rows, std::size_t n) override;
  void close(const std::string& scenario_toml, const std::string& summary_json) override;

 private:
  void flush();
  std::string path_;
  std::vector<std::size_t> columns_;
  std::FILE* f_ = nullptr;
  std::vector<char> buf_;
  std::size_t used_ = 0;
};

/// Opens an HDF5 trace (docs/trace.md, "HDF5 traces"): one chunked, extendable dataset per
/// column under /trace with its unit as an attribute; close() stores the scenario and the
/// summary. Throws OutputError.
std::unique_ptr<TraceSink> open_hdf5_trace(const std::string& path, std::vector<std::size_t> columns,
                                           const std::string& case_name);

/// Applies `--trace-every N` in front of a sink: passes rows k with k mod N = 0 and, at
/// finish(), the last row if it was not passed; collects rows into blocks.
class TraceThinner {
 public:
  TraceThinner(std::vector<TraceSink*> sinks, int every, std::size_t block_rows = 1024);
  /// The selected columns (all sinks share them).
  const std::vector<std::size_t>& columns() const { return columns_; }
  /// Row k of the run: its values for columns(), in order.
  void add(const double* row);
  /// Picks columns() out of a full row and adds it.
  void add(const sim::TraceRow& row);
  /// Passes the held last row and the buffered block on.
  void finish();

 private:
  void emit(const double* row);
  void flush();
  std::vector<TraceSink*> sinks_;
  std::vector<std::size_t> columns_;
  std::vector<double sim::TraceRow::*> members_;
  std::size_t every_, block_rows_, ncols_;
  std::vector<double> block_, last_, scratch_;
  std::size_t in_block_ = 0;
  unsigned long long k_ = 0;
  bool last_pending_ = false;
};

/// Every column index of sim::trace_columns().
std::vector<std::size_t> all_trace_columns();

/// Writes a whole in-memory trace to sinks (every `every`-th row plus the last); does not
/// close them.
void write_trace(const sim::Trace& trace, const std::vector<TraceSink*>& sinks, int every);

}  // namespace awquad::io
