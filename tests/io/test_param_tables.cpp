// GCC 12 with -fsanitize=address reports a false -Wmaybe-uninitialized inside std::function as
// std::regex instantiates it (the asan-ubsan preset builds with -Werror): off for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// docs/scenario.md's key tables against the declarations they document (math/params.hpp): every
// section whose struct declares its fields, and every registered part with parameters, has a
// table, with one row per key, and the row's unit, default and range are the declared ones.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "awquad/control/controller_registry.hpp"
#include "awquad/guidance/guidance.hpp"
#include "awquad/io/scenario_file.hpp"
#include "awquad/math/error.hpp"
#include "support/files.hpp"

namespace awquad::io {
namespace {

/// A markdown table: its heading (the last "#" line above it), and its rows by column name.
struct DocTable {
  std::string heading;
  std::vector<std::map<std::string, std::string>> rows;
};

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (auto p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

/// The cells of a table line "| a | b \| c |" (an escaped bar stays in its cell).
std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '|') {
      cur += '|';
      ++i;
    } else if (line[i] == '|') {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += line[i];
    }
  }
  return out;
}

/// Every table of the document whose header has a "key" column.
std::vector<DocTable> key_tables(const std::string& doc) {
  std::vector<DocTable> out;
  std::istringstream in(doc);
  std::string line, heading;
  std::vector<std::string> header;
  bool in_table = false, fence = false;
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) fence = !fence;
    if (fence) continue;
    if (line.rfind("#", 0) == 0) heading = trim(line.substr(line.find_first_not_of('#')));
    if (line.rfind("|", 0) != 0) {
      in_table = false;
      continue;
    }
    const std::vector<std::string> c = cells(line);
    if (!in_table) {
      in_table = true;
      header = c;
      if (std::find(header.begin(), header.end(), "key") != header.end())
        out.push_back({heading, {}});
      else
        header.clear();
      continue;
    }
    if (header.empty() || line.rfind("|---", 0) == 0) continue;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < c.size(); ++i) row[header[i]] = c[i];
    out.back().rows.push_back(row);
  }
  return out;
}

/// "`mass`" -> "mass".
std::string unquote(const std::string& cell) { return replace_all(cell, "`", ""); }

/// The numbers of a docs cell: "−" is a minus, "π" is pi ("π/2" is not handled: not used).
std::vector<double> numbers_in(std::string text) {
  text = replace_all(replace_all(text, "\u2212", "-"), "`", "");
  std::vector<double> out;
  static const std::regex number(R"((-?)(π|[0-9]+(\.[0-9]*)?([eE][-+]?[0-9]+)?))");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number);
       it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const double v = m[2] == "π" ? std::numbers::pi : std::stod(m[2].str());
    out.push_back(m[1].length() ? -v : v);
  }
  return out;
}

/// The range a docs cell states first: "[a, b]", "(a, b]", "each [a, b]", "> a", "≥ a",
/// "finite"; nullopt if none.
std::optional<Range> range_in(std::string text) {
  text = trim(replace_all(replace_all(unquote(text), "\u2212", "-"), "each ", ""));
  text = replace_all(replace_all(text, "≥", ">="), "≤", "<=");
  static const std::regex interval(R"(^([\[(])\s*([^,]+),\s*([^\])]+)([\])]))");
  std::smatch m;
  if (std::regex_search(text, m, interval)) {
    const std::vector<double> lo = numbers_in(m[2].str()), hi = numbers_in(m[3].str());
    if (lo.size() != 1 || hi.size() != 1) return std::nullopt;
    return Range{lo[0], hi[0], m[1] == "(", m[4] == ")"};
  }
  for (const char* op : {">=", ">", "<=", "<"}) {
    if (text.rfind(op, 0) != 0) continue;
    const std::vector<double> v = numbers_in(text.substr(std::string(op).size()));
    if (v.empty()) return std::nullopt;
    const std::string o = op;
    if (o[0] == '>') return o == ">=" ? Range::at_least(v[0]) : Range::greater(v[0]);
    return Range{-std::numeric_limits<double>::infinity(), v[0], true, o == "<"};
  }
  if (text.rfind("finite", 0) == 0) return Range::finite();
  return std::nullopt;
}

bool same_range(const Range& a, const Range& b) {
  return a.lo == b.lo && a.hi == b.hi && a.lo_open == b.lo_open && a.hi_open == b.hi_open;
}

/// A unit as the code spells it: "²" is "^2", "–" (no unit) is "" or, for a number, "1".
std::string code_unit(const std::string& doc_unit, bool number) {
  std::string u = replace_all(replace_all(doc_unit, "²", "^2"), "³", "^3");
  if (u == "–" || u == "-" || u.empty()) return number ? "1" : "";
  return u;
}

/// The quoted names of a cell: `"omni"`, `"depth_camera"` -> omni, depth_camera.
std::vector<std::string> quoted_in(const std::string& text) {
  std::vector<std::string> out;
  static const std::regex q("\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), q); it != std::sregex_iterator();
       ++it)
    out.push_back((*it)[1].str());
  return out;
}

/// The row a table would need for k (in failure messages, to copy into the docs).
std::string suggested_row(const KeySchema& k) {
  const auto number_text = [&] {
    std::string t;
    for (double v : k.default_values) t += (t.empty() ? "" : ", ") + format_value(v);
    return k.default_values.size() > 1 ? "[" + t + "]" : t;
  };
  std::string range = k.range.text();
  if (range.rfind("in ", 0) == 0) range = (k.type == "[float x3]" ? "each " : "") + range.substr(3);
  if (k.type == "enum") {
    range.clear();
    for (const std::string& c : k.choices) range += (range.empty() ? "`\"" : ", `\"") + c + "\"`";
  }
  if (k.type == "bool" || k.type == "string") range = "–";
  const std::string unit = k.unit.empty() ? "–" : replace_all(k.unit, "^2", "²");
  const std::string def = k.default_values.empty() ? k.default_text : number_text();
  return "| `" + k.name + "` | " + replace_all(k.type, "x3", "×3") + " | " + unit + " | `" + def +
         "` | " + range + " | " + k.doc + " |";
}

/// Checks one table against declared keys; `where` names the table in failures.
void expect_table_matches(const DocTable& t, const std::vector<KeySchema>& keys,
                          const std::vector<std::string>& also_allowed, const std::string& where) {
  std::map<std::string, const std::map<std::string, std::string>*> rows;
  for (const auto& r : t.rows) {
    const std::string key = unquote(r.at("key"));
    EXPECT_TRUE(rows.emplace(key, &r).second) << where << ": two rows for `" << key << "`";
  }
  std::set<std::string> declared;
  for (const KeySchema& k : keys) {
    declared.insert(k.name);
    const auto it = rows.find(k.name);
    if (it == rows.end()) {
      ADD_FAILURE() << where << ": no row for the declared key `" << k.name << "`; e.g.\n"
                    << suggested_row(k);
      continue;
    }
    const auto& row = *it->second;
    const std::string at = where + " `" + k.name + "`";
    const bool number = !k.default_values.empty() || k.type == "float" || k.type == "integer" ||
                        k.type == "[float x3]";
    if (row.count("unit")) {
      EXPECT_EQ(code_unit(row.at("unit"), number), k.unit) << at << ": unit";
    }
    if (row.count("type")) {
      std::string type = replace_all(row.at("type"), "×", "x");
      if (type == "boolean") type = "bool";
      EXPECT_EQ(type, k.type) << at << ": type";
    }
    const std::string def = row.at("default");
    if (!k.default_values.empty()) {
      EXPECT_EQ(numbers_in(def), k.default_values) << at << ": default " << def;
    } else if (k.default_text == "unset") {
      EXPECT_TRUE(def.rfind("unset", 0) == 0 || def.rfind("none", 0) == 0)
          << at << ": default " << def;
    } else {
      EXPECT_EQ(unquote(def), k.default_text) << at << ": default";
    }
    const std::string range = row.at("range");
    if (k.type == "enum") {
      EXPECT_EQ(quoted_in(range), k.choices) << at << ": choices " << range;
    } else if (number) {
      const std::optional<Range> r = range_in(range);
      if (!r)
        ADD_FAILURE() << at << ": no range in \"" << range << "\"";
      else
        EXPECT_TRUE(same_range(*r, k.range))
            << at << ": range \"" << range << "\", declared " << k.range.text();
    }
  }
  for (const auto& [key, row] : rows)
    if (!declared.count(key) &&
        std::find(also_allowed.begin(), also_allowed.end(), key) == also_allowed.end())
      ADD_FAILURE() << where << ": a row for `" << key << "`, which is not a key here";
}

const DocTable* table_under(const std::vector<DocTable>& tables, const std::string& heading_part) {
  for (const DocTable& t : tables)
    if (t.heading.find(heading_part) != std::string::npos) return &t;
  return nullptr;
}

std::string scenario_md() {
  return test::read_text(std::string(AWQUAD_SOURCE_DIR) + "/docs/scenario.md");
}

TEST(Docs, ScenarioMdTablesMatchTheDeclarations) {
  const std::vector<DocTable> tables = key_tables(scenario_md());
  int checked = 0;
  for (const SectionSchema& s : scenario_schema()) {
    if (s.keys.empty()) continue;  // no struct of this section declares its fields yet
    const std::string heading = "[" + s.path + "]";
    const DocTable* t = nullptr;
    for (const DocTable& d : tables)
      if (d.heading == heading) t = &d;
    if (!t) {
      ADD_FAILURE() << "docs/scenario.md: no table under a heading \"## " << heading
                    << "\" for the declared keys of " << heading;
      continue;
    }
    expect_table_matches(*t, s.keys, s.undeclared, "docs/scenario.md " + heading);
    ++checked;
  }
  EXPECT_GE(checked, 2);
}

/// A part's schema as declared keys (a part's parameters are floats with closed ranges).
std::vector<KeySchema> keys_of(const PartSchema& schema) {
  std::vector<KeySchema> out;
  for (const PartParam& p : schema)
    out.push_back(
        {p.name, "float", p.unit, Range::closed(p.min, p.max), {}, {p.default_value}, "", p.doc});
  return out;
}

TEST(Docs, ScenarioMdHasATableForEveryBuiltInPartWithParameters) {
  const std::vector<DocTable> tables = key_tables(scenario_md());
  int checked = 0;
  const auto check = [&](const std::string& kind, const PartSchema& schema) {
    if (schema.empty()) return;
    const std::string heading = "kind = \"" + kind + "\"";
    const DocTable* t = table_under(tables, heading);
    if (!t) {
      ADD_FAILURE() << "docs/scenario.md: no table under a heading with `" << heading << "`";
      return;
    }
    expect_table_matches(*t, keys_of(schema), {}, "docs/scenario.md " + heading);
    ++checked;
  };
  for (const std::string& n : control::controller_registry().names())
    check(n, control::controller_registry().get(n)->params);
  for (const std::string& n : guidance::guidance_registry().names())
    check(n, guidance::guidance_registry().get(n)->params);
  EXPECT_EQ(checked, 2);  // "cascaded" and "grid_astar"
}

// The table reader and checks above can fail: a wrong unit, default, range or a missing row is
// found in a table made for it.
TEST(Docs, TableCheckFindsEachKindOfDifference) {
  const std::vector<KeySchema> keys{
      {"mass", "float", "kg", Range::closed(1e-3, 1e4), {}, {1.01}, "", ""},
      {"inertia", "[float x3]", "kg m^2", Range::half_open(0, 1), {}, {1, 2, 3}, "", ""}};
  const auto failures = [&](const std::string& table) {
    ::testing::TestPartResultArray results;
    {
      ::testing::ScopedFakeTestPartResultReporter reporter(
          ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
      const std::vector<DocTable> t = key_tables("## [x]\n\n" + table);
      if (t.size() == 1)
        expect_table_matches(t[0], keys, {}, "[x]");
      else
        ADD_FAILURE() << "no table";
    }
    return results.size();
  };
  const std::string head =
      "| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
  const std::string inertia =
      "| `inertia` | [float ×3] | kg m² | `[1, 2, 3]` | each (0, 1] | I |\n";
  EXPECT_EQ(failures(head + "| `mass` | float | kg | `1.01` | [1e-3, 1e4] | m |\n" + inertia), 0);
  EXPECT_EQ(failures(head + "| `mass` | float | g | `1.01` | [1e-3, 1e4] | m |\n" + inertia), 1);
  EXPECT_EQ(failures(head + "| `mass` | float | kg | `1.02` | [1e-3, 1e4] | m |\n" + inertia), 1);
  EXPECT_EQ(failures(head + "| `mass` | float | kg | `1.01` | (1e-3, 1e4] | m |\n" + inertia), 1);
  EXPECT_EQ(failures(head + "| `mass` | float | kg | `1.01` | [1e-3, 1e5] | m |\n" + inertia), 1);
  EXPECT_EQ(failures(head + inertia), 1);
  EXPECT_EQ(failures(head + "| `mass` | float | kg | `1.01` | [1e-3, 1e4] | m |\n" + inertia +
                     "| `extra` | float | kg | `1` | [0, 1] | ? |\n"),
            1);
  EXPECT_EQ(failures(head + "| `mass` | float | kg | `1.01` | [1e-3, 1e4] | m |\n" +
                     "| `inertia` | [float ×3] | kg m² | `[1, 2, 4]` | each (0, 1] | I |\n"),
            1);
}

}  // namespace
}  // namespace awquad::io
