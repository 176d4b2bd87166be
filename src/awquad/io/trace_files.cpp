#include "awquad/io/trace_files.hpp"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "awquad/io/outputs.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::io {

char* append_double(char* p, double v) {
  // The compiled "{}" runs the same shortest round-trip code (Dragonbox) as the runtime "{}"
  // of fmt::format, without parsing the format string per number.
  return fmt::format_to(p, FMT_COMPILE("{}"), v);
}

TraceFormat parse_trace_format(const std::string& text, const char* field) {
  if (text == "csv") return TraceFormat::Csv;
  if (text == "hdf5") return TraceFormat::Hdf5;
  if (text == "both") return TraceFormat::Both;
  throw InputError(fmt::format("{}: expected csv, hdf5 or both, found \"{}\"", field, text));
}
bool writes_csv(TraceFormat f) { return f != TraceFormat::Hdf5; }
bool writes_hdf5(TraceFormat f) { return f != TraceFormat::Csv; }

std::vector<std::size_t> all_trace_columns() {
  std::vector<std::size_t> c(sim::trace_columns().size());
  for (std::size_t i = 0; i < c.size(); ++i) c[i] = i;
  return c;
}

// ---- CSV ----

namespace {
constexpr std::size_t kCsvBufferBytes = std::size_t{1} << 20;
}

CsvTraceWriter::CsvTraceWriter(std::string path, std::vector<std::size_t> columns)
    : path_(std::move(path)), columns_(std::move(columns)), buf_(kCsvBufferBytes) {
  f_ = std::fopen(path_.c_str(), "wb");
  if (!f_) throw OutputError(fmt::format("{}: cannot write: {}", path_, std::strerror(errno)));
  const auto& cols = sim::trace_columns();
  std::string header;
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    AWQUAD_ASSERT(columns_[c] < cols.size(), "trace column index out of range");
    header += (c ? "," : "") + std::string(cols[columns_[c]].name);
  }
  header += '\n';
  if (header.size() > buf_.size()) buf_.resize(header.size());
  std::memcpy(buf_.data(), header.data(), header.size());
  used_ = header.size();
}

CsvTraceWriter::~CsvTraceWriter() {
  if (f_) std::fclose(f_);  // not closed by close(): an error path, the file is incomplete
}

void CsvTraceWriter::flush() {
  if (used_ == 0) return;
  if (std::fwrite(buf_.data(), 1, used_, f_) != used_)
    throw OutputError(fmt::format("{}: write failed: {}", path_, std::strerror(errno ? errno : EIO)));
  used_ = 0;
}

void CsvTraceWriter::write_rows(const double* rows, std::size_t n) {
  const std::size_t nc = columns_.size();
  const std::size_t row_max = nc * (kMaxDoubleChars + 1) + 1;
  if (buf_.size() < row_max) buf_.resize(row_max);
  for (std::size_t r = 0; r < n; ++r) {
    if (buf_.size() - used_ < row_max) flush();
    char* p = buf_.data() + used_;
    const double* row = rows + r * nc;
    for (std::size_t c = 0; c < nc; ++c) {
      if (c) *p++ = ',';
      p = append_double(p, row[c]);
    }
    *p++ = '\n';
    used_ = static_cast<std::size_t>(p - buf_.data());
  }
}

void CsvTraceWriter::close(const std::string&, const std::string&) {
  if (!f_) return;
  errno = 0;
  flush();
  std::FILE* f = f_;
  f_ = nullptr;
  if (const int err = detail::write_and_close(f, std::string()))
    throw OutputError(fmt::format("{}: write failed: {}", path_, std::strerror(err)));
}

// ---- thinning and blocking ----

TraceThinner::TraceThinner(std::vector<TraceSink*> sinks, int every, std::size_t block_rows)
    : sinks_(std::move(sinks)),
      every_(static_cast<std::size_t>(std::max(every, 1))),
      block_rows_(std::max<std::size_t>(block_rows, 1)) {
  AWQUAD_ASSERT(!sinks_.empty(), "a TraceThinner needs a sink");
  columns_ = sinks_.front()->columns();
  for (const TraceSink* s : sinks_)
    AWQUAD_ASSERT(s->columns() == columns_, "the sinks of a trace share its columns");
  ncols_ = columns_.size();
  for (const std::size_t c : columns_) members_.push_back(sim::trace_columns()[c].member);
  block_.resize(block_rows_ * ncols_);
  last_.resize(ncols_);
  scratch_.resize(ncols_);
}

void TraceThinner::add(const double* row) {
  if (k_ % every_ == 0) {
    emit(row);
    last_pending_ = false;
  } else {
    std::copy(row, row + ncols_, last_.begin());
    last_pending_ = true;
  }
  ++k_;
}

void TraceThinner::add(const sim::TraceRow& row) {
  for (std::size_t c = 0; c < ncols_; ++c) scratch_[c] = row.*members_[c];
  add(scratch_.data());
}

void TraceThinner::emit(const double* row) {
  std::copy(row, row + ncols_, block_.begin() + static_cast<std::ptrdiff_t>(in_block_ * ncols_));
  if (++in_block_ == block_rows_) flush();
}

void TraceThinner::flush() {
  if (in_block_ == 0) return;
  for (TraceSink* s : sinks_) s->write_rows(block_.data(), in_block_);
  in_block_ = 0;
}

void TraceThinner::finish() {
  if (last_pending_) emit(last_.data());
  last_pending_ = false;
  flush();
}

void write_trace(const sim::Trace& trace, const std::vector<TraceSink*>& sinks, int every) {
  TraceThinner thin(sinks, every);
  for (const sim::TraceRow& r : trace) thin.add(r);
  thin.finish();
}

}  // namespace awquad::io
