#include "awquad/study/row_journal.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "awquad/io/outputs.hpp"
#include "awquad/math/error.hpp"
#include "awquad/study/sweep.hpp"

namespace awquad::study {

namespace {

std::string header_line(const std::string& sweep_id) {
  return fmt::format("awquad sweep rows 1 {}\n", sweep_id);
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

// Parses the records after the header; stops at the first torn or damaged one. Returns the
// length of the valid prefix of `text`.
std::size_t parse_records(const std::string& text, std::size_t pos,
                          std::map<RowJournal::Key, std::string>& out) {
  while (pos < text.size()) {
    std::size_t sample = 0, c = 0, bytes = 0;
    char hash[17] = {};
    int used = 0;
    std::size_t eol = pos;  // one past the 4th space: the end of "<sample> <case> <bytes> <hash> "
    for (int i = 0; i < 4 && eol != std::string::npos; ++i) {
      eol = text.find(' ', eol);
      if (eol != std::string::npos) ++eol;
    }
    if (eol == std::string::npos || eol - pos > 80) break;
    const std::string head = text.substr(pos, eol - pos);
    if (std::sscanf(head.c_str(), "%zu %zu %zu %16s %n", &sample, &c, &bytes, hash, &used) != 4 ||
        static_cast<std::size_t>(used) != head.size() || std::strlen(hash) != 16)
      break;
    const std::size_t start = eol;
    if (start + bytes > text.size()) break;
    std::string row = text.substr(start, bytes);
    if (fnv1a64_hex(row) != hash || row.empty() || row.back() != '\n') break;
    out[{sample, c}] = std::move(row);
    pos = start + bytes;
  }
  return pos;
}

}  // namespace

RowJournal::RowJournal(std::string path, std::string sweep_id, bool resume) : path_(std::move(path)) {
  const std::string header = header_line(sweep_id);
  std::size_t keep = 0;
  if (resume) {
    std::ifstream in(path_, std::ios::binary);
    if (in) {
      std::stringstream ss;
      ss << in.rdbuf();
      const std::string text = ss.str();
      const std::string first = text.substr(0, text.find('\n') + 1);
      if (!text.empty() && first != header)
        throw InputError(fmt::format(
            "--resume: {} holds the rows of another sweep (or another awquad version, scenario or "
            "shard); run without --resume to start afresh",
            path_));
      if (!text.empty()) keep = parse_records(text, header.size(), done_);
    }
  }
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw io::OutputError(fmt::format("{}: cannot write: {}", path_, std::strerror(errno)));
  // Drop what is not kept (a torn last record, or a fresh start), then append from there.
  if (::ftruncate(fd_, static_cast<off_t>(keep)) != 0)
    throw io::OutputError(fmt::format("{}: cannot truncate: {}", path_, std::strerror(errno)));
  if (keep == 0) write_all(fd_, header, path_);
}

RowJournal::~RowJournal() {
  if (fd_ >= 0) ::close(fd_);
}

void RowJournal::append(std::size_t sample, std::size_t c, const std::string& row) {
  const std::string rec = fmt::format("{} {} {} {} {}", sample, c, row.size(), fnv1a64_hex(row), row);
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
