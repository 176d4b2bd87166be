#include "awquad/sim/trace.hpp"

#include <algorithm>

#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"

namespace awquad::sim {

#define AWQUAD_TRACE_COUNT(name, unit, group, value) +1
static_assert(sizeof(TraceRow) == (0 AWQUAD_TRACE_COLUMNS(AWQUAD_TRACE_COUNT)) * sizeof(double),
              "TraceRow is exactly the columns of AWQUAD_TRACE_COLUMNS");
#undef AWQUAD_TRACE_COUNT

const std::vector<TraceColumn>& trace_columns() {
#define AWQUAD_TRACE_ENTRY(name, unit, group, value) \
  {#name, &TraceRow::name, unit, group, [](const StepView& v) -> double { return value; }},
  static const std::vector<TraceColumn> cols = {AWQUAD_TRACE_COLUMNS(AWQUAD_TRACE_ENTRY)};
#undef AWQUAD_TRACE_ENTRY
  return cols;
}

void fill_trace_row(TraceRow& row, const StepView& v) {
#define AWQUAD_TRACE_FILL(name, unit, group, value) row.name = value;
  AWQUAD_TRACE_COLUMNS(AWQUAD_TRACE_FILL)
#undef AWQUAD_TRACE_FILL
}

const std::vector<std::string>& trace_groups() {
  static const std::vector<std::string> groups = [] {
    std::vector<std::string> g;
    for (const TraceColumn& c : trace_columns())
      if (std::find(g.begin(), g.end(), c.group) == g.end()) g.emplace_back(c.group);
    return g;
  }();
  return groups;
}

std::vector<std::size_t> select_trace_columns(std::string_view list, std::string_view field) {
  const auto& cols = trace_columns();
  std::vector<bool> keep(cols.size(), false);
  keep[0] = true;  // t
  std::vector<std::string> valid = trace_groups();
  valid.emplace_back("all");
  for (const TraceColumn& c : cols) valid.emplace_back(c.name);
  std::size_t pos = 0;
  while (pos <= list.size()) {
    const std::size_t comma = std::min(list.find(',', pos), list.size());
    std::string_view item = list.substr(pos, comma - pos);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    pos = comma + 1;
    if (item.empty()) continue;
    bool found = false;
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (item == "all" || item == cols[i].group || item == cols[i].name) keep[i] = found = true;
    if (!found)
      throw InputError(std::string(field) + " = \"" + user_text(list) + "\": unknown column or group \"" +
                       user_text(item) + "\"; expected column names or groups (all, " +
                       [&] {
                         std::string s;
                         for (const auto& g : trace_groups()) s += (s.empty() ? "" : ", ") + g;
                         return s;
                       }() +
                       ")" + did_you_mean(item, valid));
  }
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (keep[i]) idx.push_back(i);
  return idx;
}

}  // namespace awquad::sim
