// HDF5 traces (docs/trace.md, "HDF5 traces"), with the C API of libhdf5 (1.10, serial).
//
// Layout of trace.h5:
//   /trace/<column>   1-D float64 dataset per column (file order), chunked and extendable,
//                     attribute "unit" (UTF-8 string)
//   /trace            attribute "columns": the column names in file order
//   /scenario         scalar UTF-8 string: the resolved scenario (TOML)
//   /summary          scalar UTF-8 string: summary.json of the run
//   /                 attributes "awquad_version", "case", "format" ("awquad-trace-1")
#include <hdf5.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "awquad/io/outputs.hpp"
#include "awquad/io/trace_files.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/version.hpp"

namespace awquad::io {

namespace {

// Rows per chunk of every column dataset (16 KiB of doubles), and per write: the column block
// of a file is then 1.4 MiB for the 89 columns, not 5.8 MiB of pages to fault in per case.
constexpr hsize_t kChunkRows = 2048;
// Rows per transposition tile in write_rows (32 rows x 89 columns = 22 KiB).
constexpr std::size_t kTileRows = 32;

// An hid_t closed by the given function when it goes out of scope.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      close_ = o.close_;
      o.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  /// Gives up ownership (the caller closes it).
  hid_t release() {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// libhdf5 1.10 keeps a file whose H5Fclose failed (its last flush hit a full disk) among its
// open files, half torn down, and its clean-up at exit (H5_term_library, from atexit) then
// crashes on it. awquad closes every file it opened itself, so that clean-up is turned off:
// H5dont_atexit() has to come before the library's first use, hence at load time. (Calling
// H5Fclose again, or H5close(), on such a file crashes as well: a failed close is never
// retried; the library has closed its descriptor already.)
[[maybe_unused]] const bool kNoHdf5AtExit = [] {
  H5dont_atexit();
  return true;
}();

// Errors become OutputErrors instead of HDF5's own printout (the setting is per thread in a
// thread-safe libhdf5, so every writer sets it).
void silence_hdf5_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

class Hdf5TraceWriter final : public TraceSink {
 public:
  Hdf5TraceWriter(std::string path, std::vector<std::size_t> columns, const std::string& case_name)
      : path_(std::move(path)), columns_(std::move(columns)) {
    silence_hdf5_errors();
    const auto& cols = sim::trace_columns();
    file_ = Handle(H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    check(file_.get(), "cannot create the file");
    string_type_ = Handle(H5Tcopy(H5T_C_S1), H5Tclose);
    check(string_type_.get(), "H5Tcopy");
    check(H5Tset_size(string_type_.get(), H5T_VARIABLE), "H5Tset_size");
    check(H5Tset_cset(string_type_.get(), H5T_CSET_UTF8), "H5Tset_cset");
    string_attribute(file_.get(), "format", "awquad-trace-1");
    string_attribute(file_.get(), "awquad_version", kVersion);
    string_attribute(file_.get(), "case", case_name);

    group_ = Handle(H5Gcreate2(file_.get(), "trace", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    check(group_.get(), "cannot create the group /trace");
    {
      std::vector<const char*> names;
      for (const std::size_t c : columns_) names.push_back(cols[c].name);
      const hsize_t n = names.size();
      Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
      Handle attr(H5Acreate2(group_.get(), "columns", string_type_.get(), space.get(), H5P_DEFAULT,
                             H5P_DEFAULT),
                  H5Aclose);
      check(attr.get(), "cannot create the attribute /trace:columns");
      check(H5Awrite(attr.get(), string_type_.get(), names.data()), "cannot write /trace:columns");
    }
    const hsize_t zero = 0, unlimited = H5S_UNLIMITED, chunk = kChunkRows;
    Handle space(H5Screate_simple(1, &zero, &unlimited), H5Sclose);
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    check(H5Pset_chunk(dcpl.get(), 1, &chunk), "H5Pset_chunk");
    // Every row is written, so HDF5 never needs to pre-fill a chunk with the fill value.
    check(H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER), "H5Pset_fill_time");
    // No chunk cache: every write is whole chunks (flush() writes kChunkRows rows, only the
    // last write of a file is shorter), which then go to the file directly instead of being
    // held per dataset until the file closes.
    Handle dapl(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
    check(H5Pset_chunk_cache(dapl.get(), 0, 0, H5D_CHUNK_CACHE_W0_DEFAULT), "H5Pset_chunk_cache");
    for (const std::size_t c : columns_) {
      AWQUAD_ASSERT(c < cols.size(), "trace column index out of range");
      Handle ds(H5Dcreate2(group_.get(), cols[c].name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                           dcpl.get(), dapl.get()),
                H5Dclose);
      check(ds.get(), fmt::format("cannot create the dataset /trace/{}", cols[c].name));
      string_attribute(ds.get(), "unit", cols[c].unit);
      datasets_.push_back(std::move(ds));
    }
    block_.resize(columns_.size() * kChunkRows);
  }

  const std::vector<std::size_t>& columns() const override { return columns_; }

  void write_rows(const double* rows, std::size_t n) override {
    // Transposes the row-major rows into the column-major block in tiles of kTileRows rows
    // (the tile stays in L1 while each column's run is stored contiguously), instead of one
    // store per column per row 16 KiB apart.
    const std::size_t nc = columns_.size();
    while (n > 0) {
      const std::size_t take = std::min(n, static_cast<std::size_t>(kChunkRows) - in_block_);
      for (std::size_t r0 = 0; r0 < take; r0 += kTileRows) {
        const std::size_t r1 = std::min(take, r0 + kTileRows);
        for (std::size_t c = 0; c < nc; ++c) {
          double* out = block_.data() + c * kChunkRows + in_block_;
          const double* in = rows + c;
          for (std::size_t r = r0; r < r1; ++r) out[r] = in[r * nc];
        }
      }
      in_block_ += take;
      rows += take * nc;
      n -= take;
      if (in_block_ == kChunkRows) flush();
    }
  }

  void close(const std::string& scenario_toml, const std::string& summary_json) override {
    if (file_.get() < 0) return;
    flush();
    string_dataset("scenario", scenario_toml);
    string_dataset("summary", summary_json);
    datasets_.clear();
    group_.reset();
    string_type_.reset();
    check(H5Fflush(file_.get(), H5F_SCOPE_LOCAL), "flush failed");
    check(H5Fclose(file_.release()), "close failed");
  }

 private:
  void check(long long status, const std::string& what) const {
    if (status < 0) throw OutputError(fmt::format("{}: HDF5: {}", path_, what));
  }

  void string_attribute(hid_t on, const char* name, const std::string& value) {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle attr(H5Acreate2(on, name, string_type_.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
    check(attr.get(), fmt::format("cannot create the attribute {}", name));
    const char* p = value.c_str();
    check(H5Awrite(attr.get(), string_type_.get(), &p), fmt::format("cannot write the attribute {}", name));
  }

  void string_dataset(const char* name, const std::string& value) {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle ds(H5Dcreate2(file_.get(), name, string_type_.get(), space.get(), H5P_DEFAULT,
                         H5P_DEFAULT, H5P_DEFAULT),
              H5Dclose);
    check(ds.get(), fmt::format("cannot create the dataset /{}", name));
    const char* p = value.c_str();
    // One string: a small conversion buffer (the default is 1 MiB, allocated zeroed, twice).
    Handle dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
    check(H5Pset_buffer(dxpl.get(), 4096, nullptr, nullptr), "H5Pset_buffer");
    check(H5Dwrite(ds.get(), string_type_.get(), H5S_ALL, H5S_ALL, dxpl.get(), &p),
          fmt::format("cannot write the dataset /{}", name));
  }

  // Appends the buffered rows to every column dataset.
  void flush() {
    if (in_block_ == 0) return;
    // Whole chunks go to the file as they are (H5Dwrite_chunk: no selection, conversion or
    // chunk buffer, so the library's global lock is held briefly). The stored type is the
    // native double of this little-endian build; the tail of a last, short chunk is zero and
    // lies beyond the dataset's extent, so readers never see it.
    static_assert(std::endian::native == std::endian::little,
                  "trace.h5 stores the in-memory doubles as IEEE little-endian");
    const hsize_t start = rows_, total = rows_ + in_block_;
    for (std::size_t c = 0; c < datasets_.size(); ++c) {
      double* chunk = block_.data() + c * kChunkRows;
      std::fill(chunk + in_block_, chunk + kChunkRows, 0.0);
      const hid_t ds = datasets_[c].get();
      check(H5Dset_extent(ds, &total), "cannot extend a dataset");
      errno = 0;
      if (H5Dwrite_chunk(ds, H5P_DEFAULT, 0, &start, kChunkRows * sizeof(double), chunk) < 0)
        check(-1, errno != 0 ? fmt::format("write failed: {}", std::strerror(errno))
                             : std::string("write failed (disk full?)"));
    }
    rows_ = total;
    in_block_ = 0;
  }

  std::string path_;
  std::vector<std::size_t> columns_;
  Handle file_, string_type_, group_;
  std::vector<Handle> datasets_;
  std::vector<double> block_;  // column-major: block_[c * kChunkRows + r]
  std::size_t in_block_ = 0;
  hsize_t rows_ = 0;
};

}  // namespace

std::unique_ptr<TraceSink> open_hdf5_trace(const std::string& path, std::vector<std::size_t> columns,
                                           const std::string& case_name) {
  return std::make_unique<Hdf5TraceWriter>(path, std::move(columns), case_name);
}

}  // namespace awquad::io
