#include "awquad/study/row_journal.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>
#include <set>
#include <vector>

#include "awquad/io/escape.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/math/error.hpp"
#include "awquad/study/sweep.hpp"

namespace awquad::study {

namespace {

/// Format 2: the checksum covers the key and the length as well as the row.
std::string header_line(const std::string& sweep_id) {
  return fmt::format("awquad sweep rows 2 {}\n", sweep_id);
}

std::string record_head(std::size_t sample, std::size_t c, std::size_t bytes) {
  return fmt::format("{} {} {} ", sample, c, bytes);
}

void write_all(int fd, const std::string& s, const std::string& path) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::write(fd, s.data() + off, s.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw io::OutputError(fmt::format("{}: write failed: {}", path, std::strerror(errno ? errno : EIO)));
    off += static_cast<std::size_t>(n);
  }
}

std::string kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISLNK(m)) return "a symbolic link";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

[[noreturn]] void refuse(const std::string& path, const std::string& what) {
  throw InputError(
      fmt::format("{}: {}, not a sweep journal awquad wrote; awquad does not follow "
                  "links or open special files in --out: remove it or choose "
                  "another --out",
                  path, what));
}

/// A decimal number as append() writes it: digits only, no leading zero, at most 19 digits.
std::optional<std::size_t> parse_count(std::string_view s) {
  if (s.empty() || s.size() > 19 || (s.size() > 1 && s[0] == '0')) return std::nullopt;
  std::size_t v = 0;
  for (const char ch : s) {
    if (ch < '0' || ch > '9') return std::nullopt;
    v = v * 10 + static_cast<std::size_t>(ch - '0');
  }
  return v;
}

/// Buffered reading of a descriptor from its start, never more than asked for plus a block.
class Reader {
 public:
  explicit Reader(int fd) : fd_(fd) {}
  /// Buffers at least n bytes when the file has them; returns the bytes buffered.
  std::size_t want(std::size_t n) {
    while (buf_.size() - pos_ < n && !eof_) {
      if (pos_ > 0 && pos_ >= buf_.size() / 2) {
        buf_.erase(0, pos_);
        pos_ = 0;
      }
      char block[1 << 16];
      const ssize_t r = ::read(fd_, block, sizeof block);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) {
        eof_ = true;  // a read error ends the valid prefix like the end of the file
        break;
      }
      buf_.append(block, static_cast<std::size_t>(r));
    }
    return buf_.size() - pos_;
  }
  std::string_view view() const { return std::string_view(buf_).substr(pos_); }
  void consume(std::size_t n) {
    pos_ += n;
    offset_ += n;
  }
  std::size_t offset() const { return offset_; }

 private:
  int fd_;
  std::string buf_;
  std::size_t pos_ = 0, offset_ = 0;
  bool eof_ = false;
};

/// What a row of (sample, case) must look like in this sweep.
struct RowCheck {
  const Sweep& sweep;
  const Shard& shard;
  std::size_t columns = 0, case_column = 0;

  RowCheck(const Sweep& sw, const Shard& sh) : sweep(sw), shard(sh) {
    std::string header = sw.csv_header();
    if (!header.empty() && header.back() == '\n') header.pop_back();
    columns = io::split_csv_line(header).size();
    case_column = 1 + sw.params().size();
  }
  bool key_ok(std::size_t sample, std::size_t c) const {
    return sample < sweep.sample_count() && shard.count > 0 &&
           sample % shard.count == shard.index && c < sweep.cases().size();
  }
  bool row_ok(std::size_t sample, std::size_t c, std::string_view row) const {
    if (row.empty() || row.back() != '\n') return false;
    const std::vector<std::string> recs = io::csv_records(row);
    if (recs.size() != 1) return false;
    const std::vector<std::string> f = io::split_csv_line(recs[0]);
    return f.size() == columns && case_column < f.size() && f[0] == std::to_string(sample) &&
           f[case_column] == sweep.cases()[c].name;
  }
};

/// Reads the records after the header; stops at the first torn or damaged one.
void parse_records(Reader& in, const RowCheck& check, std::map<RowJournal::Key, std::string>& out) {
  constexpr std::size_t kMaxHead = 80;  // "<sample> <case> <bytes> <16 hex> "
  while (true) {
    const std::size_t avail = in.want(kMaxHead);
    if (avail == 0) return;
    const std::string_view v = in.view().substr(0, std::min(avail, kMaxHead));
    std::size_t sp[4], at = 0;
    bool found = true;
    for (std::size_t& s : sp) {
      s = v.find(' ', at);
      if (s == std::string_view::npos) {
        found = false;
        break;
      }
      at = s + 1;
    }
    if (!found) return;
    const auto sample = parse_count(v.substr(0, sp[0]));
    const auto c = parse_count(v.substr(sp[0] + 1, sp[1] - sp[0] - 1));
    const auto bytes = parse_count(v.substr(sp[1] + 1, sp[2] - sp[1] - 1));
    const std::string hash(v.substr(sp[2] + 1, sp[3] - sp[2] - 1));
    if (!sample || !c || !bytes || *bytes == 0 || *bytes > kMaxRowBytes || hash.size() != 16)
      return;
    const std::size_t head = sp[3] + 1;
    if (in.want(head + *bytes) < head + *bytes) return;  // torn
    const std::string_view whole = in.view().substr(0, head + *bytes);
    const std::string_view row = whole.substr(head);
    std::string covered(whole.substr(0, sp[2] + 1));  // "<sample> <case> <bytes> "
    covered.append(row);
    if (fnv1a64_hex(covered) != hash) return;
    if (!check.key_ok(*sample, *c) || out.count({*sample, *c}) || !check.row_ok(*sample, *c, row))
      return;
    out[{*sample, *c}] = std::string(row);
    in.consume(head + *bytes);
  }
}

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
  int release() {
    const int f = fd;
    fd = -1;
    return f;
  }
};

}  // namespace

std::string RowJournal::record(std::size_t sample, std::size_t c, std::string_view row) {
  const std::string head = record_head(sample, c, row.size());
  std::string covered = head;
  covered.append(row);
  return fmt::format("{}{} {}", head, fnv1a64_hex(covered), row);
}

RowJournal::RowJournal(std::string path, const Sweep& sweep, const Shard& shard, bool resume)
    : path_(std::move(path)) {
  const std::string header = header_line(sweep.journal_id(shard));
  struct stat lst {};
  const bool exists = ::lstat(path_.c_str(), &lst) == 0;
  if (!exists && errno != ENOENT)
    throw io::OutputError(fmt::format("{}: cannot read: {}", path_, std::strerror(errno)));
  Fd fd;
  std::size_t keep = 0;
  if (exists && resume) {
    if (!S_ISREG(lst.st_mode)) refuse(path_, "is " + kind_of(lst.st_mode));
    // O_NOFOLLOW | O_NONBLOCK: what replaced the file meanwhile is neither followed nor waited for.
    fd.fd = ::open(path_.c_str(), O_RDWR | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd.fd < 0) {
      if (errno == ELOOP) refuse(path_, "is a symbolic link");
      throw io::OutputError(fmt::format("{}: cannot open: {}", path_, std::strerror(errno)));
    }
    struct stat st {};
    if (::fstat(fd.fd, &st) != 0)
      throw io::OutputError(fmt::format("{}: cannot open: {}", path_, std::strerror(errno)));
    if (!S_ISREG(st.st_mode)) refuse(path_, "is " + kind_of(st.st_mode));
    if (st.st_nlink != 1) refuse(path_, fmt::format("has {} hard links", st.st_nlink));
    Reader in(fd.fd);
    const std::size_t got = in.want(header.size());
    const std::string_view first = in.view().substr(0, std::min(got, header.size()));
    if (got < header.size() && header.starts_with(first)) {
      // Empty, or killed while writing the header: nothing to keep.
    } else if (first != header) {
      throw InputError(fmt::format(
          "--resume: {} holds the rows of another sweep (or another awquad version, scenario or "
          "shard); run without --resume to start afresh",
          path_));
    } else {
      in.consume(header.size());
      parse_records(in, RowCheck(sweep, shard), done_);
      keep = in.offset();
      dropped_bytes_ = static_cast<std::size_t>(st.st_size) -
                       std::min(keep, static_cast<std::size_t>(st.st_size));
    }
  } else {
    if (exists) {
      // A fresh start: an old journal (or a link of its name) is removed, never written through.
      if (!S_ISREG(lst.st_mode) && !S_ISLNK(lst.st_mode))
        refuse(path_, "is " + kind_of(lst.st_mode));
      if (::unlink(path_.c_str()) != 0)
        throw io::OutputError(
            fmt::format("{}: cannot remove the old journal: {}", path_, std::strerror(errno)));
    }
  }
  if (fd.fd < 0) {
    fd.fd =
        ::open(path_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_NOCTTY | O_CLOEXEC, 0644);
    if (fd.fd < 0)
      throw io::OutputError(fmt::format("{}: cannot write: {}", path_, std::strerror(errno)));
  }
  // Drop what is not kept (a torn or damaged record and all after it), then append from there.
  if (::ftruncate(fd.fd, static_cast<off_t>(keep)) != 0)
    throw io::OutputError(fmt::format("{}: cannot truncate: {}", path_, std::strerror(errno)));
  const int flags = ::fcntl(fd.fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd.fd, F_SETFL, (flags & ~O_NONBLOCK) | O_APPEND) != 0)
    throw io::OutputError(
        fmt::format("{}: cannot open for appending: {}", path_, std::strerror(errno)));
  if (keep == 0) write_all(fd.fd, header, path_);
  fd_ = fd.release();
}

RowJournal::~RowJournal() {
  if (fd_ >= 0) ::close(fd_);
}

void RowJournal::append(std::size_t sample, std::size_t c, const std::string& row) {
  const std::string rec = record(sample, c, row);
  const std::lock_guard<std::mutex> lock(mu_);
  write_all(fd_, rec, path_);
  ++appended_;
}

void RowJournal::remove() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(path_.c_str());
}

}  // namespace awquad::study
