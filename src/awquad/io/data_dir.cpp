#include "awquad/io/data_dir.hpp"

#include <cstdlib>
#include <filesystem>

namespace awquad::io {

std::string executable_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

std::string data_dir() {
  if (const char* e = std::getenv("AWQUAD_DATA_DIR"); e && *e) return e;
  const std::string exe = executable_dir();
  if (exe.empty()) return "share/awquad";
  return (std::filesystem::path(exe).parent_path() / "share" / "awquad").lexically_normal().string();
}

}  // namespace awquad::io
