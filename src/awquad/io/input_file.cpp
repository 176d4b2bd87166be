#include "awquad/io/input_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>

#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"

namespace awquad::io {

namespace {

std::string size_text(std::uint64_t bytes) {
  if (bytes >= (std::uint64_t{1} << 20) && bytes % (std::uint64_t{1} << 20) == 0)
    return fmt::format("{} MiB", bytes >> 20);
  return fmt::format("{} bytes", bytes);
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

}  // namespace

namespace {

std::optional<std::string> read_bounded(const std::string& path, std::string_view what,
                                        std::uint64_t max_bytes, bool absent_ok) {
  const std::string shown = user_text(path);
  const auto fail = [&](const std::string& why) {
    throw InputError(fmt::format("{}: cannot read the {}: {}", shown, what, why));
  };
  if (path.empty()) throw InputError(fmt::format("the {} path is empty", what));
  // O_NONBLOCK: opening a FIFO without a writer must not wait; the type check below refuses it.
  const Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY));
  if (fd.get() < 0) {
    if (absent_ok && errno == ENOENT) return std::nullopt;
    fail(std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) fail(std::strerror(errno));
  if (S_ISDIR(st.st_mode)) fail("it is a directory, expected a file");
  if (!S_ISREG(st.st_mode))
    fail("it is not a regular file (a device, FIFO or socket), expected a file");
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes)
    fail(fmt::format("it holds {} bytes, more than the limit of {}",
                     static_cast<std::uint64_t>(st.st_size), size_text(max_bytes)));
  std::string text;
  text.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  while (true) {
    const ssize_t n = ::read(fd.get(), buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(std::strerror(errno));
    }
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > max_bytes)
      fail(fmt::format("it holds more than the limit of {}", size_text(max_bytes)));
    text.append(buf, static_cast<std::size_t>(n));
  }
  return text;
}

}  // namespace

std::string read_input_file(const std::string& path, std::string_view what,
                            std::uint64_t max_bytes) {
  return *read_bounded(path, what, max_bytes, false);
}

std::optional<std::string> read_input_file_if_present(const std::string& path,
                                                      std::string_view what,
                                                      std::uint64_t max_bytes) {
  return read_bounded(path, what, max_bytes, true);
}

}  // namespace awquad::io
