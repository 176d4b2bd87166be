#include "awquad/io/key_path.hpp"

#include <fmt/format.h>

#include <cctype>
#include <limits>

#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"

namespace awquad::io {

std::vector<PathStep> parse_key_path(const std::string& key) {
  std::vector<PathStep> steps;
  std::size_t i = 0;
  auto name_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  };
  const auto fail = [&](const std::string& what) -> void {
    throw InputError(fmt::format("key \"{}\": {}; expected a dotted path such as wind.magnitude, "
                                 "gains.K_a[0] or obstacles[0].radius",
                                 user_text(key), what));
  };
  if (key.empty()) fail("empty");
  while (i < key.size()) {
    std::size_t j = i;
    while (j < key.size() && name_char(key[j])) ++j;
    if (j == i) fail(fmt::format("a key name is missing at character {}", i + 1));
    steps.push_back({key.substr(i, j - i), 0});
    i = j;
    while (i < key.size() && key[i] == '[') {
      std::size_t k = i + 1;
      while (k < key.size() && key[k] >= '0' && key[k] <= '9') ++k;
      if (k == i + 1 || k >= key.size() || key[k] != ']' || k - i - 1 > 9) fail("malformed index");
      steps.push_back({"", static_cast<std::size_t>(std::stoul(key.substr(i + 1, k - i - 1)))});
      i = k + 1;
    }
    if (i < key.size()) {
      if (key[i] != '.' || i + 1 == key.size())
        fail(fmt::format("unexpected \"{}\"", user_text(key.substr(i))));
      ++i;
    }
  }
  return steps;
}

}  // namespace awquad::io
