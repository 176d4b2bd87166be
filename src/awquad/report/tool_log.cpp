#include "awquad/report/tool_log.hpp"

#include <sstream>
#include <vector>

#include "awquad/io/input_file.hpp"
#include "awquad/math/error.hpp"

namespace awquad::report {

std::string log_tail(const std::string& path) {
  std::string text;
  try {
    text = io::read_input_file_if_present(path, "log", kMaxToolLogBytes).value_or(std::string());
  } catch (const InputError& e) {
    return std::string("\n    (") + e.what() + ")";
  }
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::string s;
  for (std::size_t i = lines.size() > 6 ? lines.size() - 6 : 0; i < lines.size(); ++i)
    s += "\n    " + lines[i];
  return s;
}

}  // namespace awquad::report
