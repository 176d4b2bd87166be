#include "awquad/io/mat_file.hpp"

#include <fmt/format.h>
#include <matio.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <set>
#include <unistd.h>

#include "awquad/io/outputs.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/names.hpp"
#include "awquad/math/user_text.hpp"

namespace awquad::io {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct VarDeleter {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using VarPtr = std::unique_ptr<matvar_t, VarDeleter>;

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
using MatPtr = std::unique_ptr<mat_t, MatCloser>;

// ---- Builders (each returns an owned variable; matio copies the data) ----

VarPtr make_column(const char* name, const std::vector<double>& v) {
  size_t dims[2] = {v.size(), 1};
  // matio wants a non-const pointer even when it copies; an empty vector still needs one.
  double dummy = 0.0;
  void* data = v.empty() ? static_cast<void*>(&dummy) : const_cast<double*>(v.data());
  VarPtr p(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data, 0));
  if (!p) throw OutputError(fmt::format("matio: cannot create the variable {}", name));
  return p;
}

VarPtr make_scalar(const char* name, double x) {
  size_t dims[2] = {1, 1};
  VarPtr p(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &x, 0));
  if (!p) throw OutputError(fmt::format("matio: cannot create the variable {}", name));
  return p;
}

VarPtr make_row(const char* name, std::initializer_list<double> xs) {
  std::vector<double> v(xs);
  size_t dims[2] = {1, v.size()};
  VarPtr p(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, v.data(), 0));
  if (!p) throw OutputError(fmt::format("matio: cannot create the variable {}", name));
  return p;
}

VarPtr make_string(const char* name, const std::string& s) {
  size_t dims[2] = {1, s.size()};
  char dummy = 0;
  void* data = s.empty() ? static_cast<void*>(&dummy) : const_cast<char*>(s.data());
  VarPtr p(Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UTF8, 2, dims, data, 0));
  if (!p) throw OutputError(fmt::format("matio: cannot create the string {}", name));
  return p;
}

/// A 1 x n struct array with the given field names (fields set later).
VarPtr make_struct(const char* name, const std::vector<std::string>& fields, size_t n = 1) {
  std::vector<const char*> f;
  for (const auto& s : fields) f.push_back(s.c_str());
  size_t dims[2] = {1, n};
  VarPtr p(Mat_VarCreateStruct(name, 2, dims, f.data(), static_cast<unsigned>(f.size())));
  if (!p) throw OutputError(fmt::format("matio: cannot create the struct {}", name));
  return p;
}

void set_field(matvar_t* st, const char* field, size_t index, VarPtr value) {
  // On success matio takes ownership of value and hands back the field it replaced.
  VarPtr old(Mat_VarSetStructFieldByName(st, field, index, value.get()));
  if (Mat_VarGetStructFieldByName(st, field, index) != value.get())
    throw OutputError(fmt::format("matio: cannot set the field {}", field));
  (void)value.release();
}

/// A struct built field by field, in order.
class StructBuilder {
 public:
  void add(const std::string& field, VarPtr value) {
    names_.push_back(field);
    values_.push_back(std::move(value));
  }
  void add(const std::string& field, double x) { add(field, make_scalar(field.c_str(), x)); }
  void add(const std::string& field, const std::string& s) {
    add(field, make_string(field.c_str(), s));
  }
  void add(const std::string& field, const char* s) { add(field, std::string(s)); }
  VarPtr build(const char* name) {
    VarPtr st = make_struct(name, names_);
    for (std::size_t i = 0; i < names_.size(); ++i)
      set_field(st.get(), names_[i].c_str(), 0, std::move(values_[i]));
    names_.clear();
    values_.clear();
    return st;
  }

 private:
  std::vector<std::string> names_;
  std::vector<VarPtr> values_;
};

double opt_or_nan(const std::optional<double>& v) { return v ? *v : kNaN; }

VarPtr case_struct(const std::string& var, const sim::Trace& trace, int every) {
  const auto& cols = sim::trace_columns();
  const std::size_t step = static_cast<std::size_t>(std::max(every, 1));
  std::vector<std::size_t> rows;
  for (std::size_t k = 0; k < trace.size(); ++k)
    if (k % step == 0 || k + 1 == trace.size()) rows.push_back(k);
  StructBuilder b;
  std::vector<double> col(rows.size());
  for (const auto& c : cols) {
    for (std::size_t i = 0; i < rows.size(); ++i) col[i] = trace[rows[i]].*(c.member);
    b.add(c.name, make_column(c.name, col));
  }
  return b.build(var.c_str());
}

VarPtr summary_struct(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs,
                      const std::vector<std::string>& vars, int every) {
  const auto& c = sc.controller;
  const auto& g = c.gains;

  StructBuilder gains;
  gains.add("K_omega", make_row("K_omega", {g.K_omega.x(), g.K_omega.y(), g.K_omega.z()}));
  gains.add("K_a", make_row("K_a", {g.K_a.x(), g.K_a.y(), g.K_a.z()}));
  gains.add("K_w", g.K_w);
  gains.add("K_abar", g.K_abar);
  gains.add("K_u", g.K_u);
  gains.add("K_v", g.K_v);
  gains.add("K_Phi", make_row("K_Phi", {g.K_Phi.x(), g.K_Phi.y(), g.K_Phi.z()}));

  StructBuilder settings;
  settings.add("derivatives", control::to_string(c.derivatives));
  settings.add("model_thrust", control::to_string(c.model_thrust));
  settings.add("awc_loop", control::to_string(c.awc_loop));
  settings.add("reference_order", static_cast<double>(c.reference_order));
  settings.add("reference_pole", c.reference_pole);
  settings.add("control_rate_hz", sc.simulation.control_rate_hz);
  settings.add("dt", sc.simulation.dt_s);
  settings.add("duration", sc.simulation.duration_s);
  settings.add("rotor_speed_max", sc.vehicle.rotor_speed_max);
  settings.add("mass", sc.vehicle.mass_kg);
  settings.add("start", make_row("start", {sc.start_W.x(), sc.start_W.y(), sc.start_W.z()}));
  settings.add("goal", make_row("goal", {sc.goal_W.x(), sc.goal_W.y(), sc.goal_W.z()}));
  settings.add("trace_every", static_cast<double>(std::max(every, 1)));
  settings.add("line", settings_line(sc));
  settings.add("gains", gains.build("gains"));

  StructBuilder units;
  for (const auto& col : sim::trace_columns()) units.add(col.name, col.unit);

  const std::vector<std::string> case_fields = {
      "name", "variable", "saturation", "awc", "outcome", "end_time_s", "distance_m",
      "paper_distance_m", "arrival_time_s", "distance_at_arrival_m", "min_clearance_m",
      "peak_rotor_speed_cmd", "peak_rotor_speed_applied", "saturated_percent",
      "final_goal_distance_m", "control_steps"};
  VarPtr cases = make_struct("cases", case_fields, runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& r = runs[i];
    const auto& m = r.metrics;
    auto put = [&](const char* f, VarPtr v) { set_field(cases.get(), f, i, std::move(v)); };
    auto num = [&](const char* f, double x) { put(f, make_scalar(f, x)); };
    put("name", make_string("name", r.case_spec.name));
    put("variable", make_string("variable", vars[i]));
    num("saturation", r.case_spec.saturation ? 1.0 : 0.0);
    num("awc", r.case_spec.awc ? 1.0 : 0.0);
    put("outcome", make_string("outcome", sim::to_string(m.outcome)));
    num("end_time_s", m.end_time_s);
    num("distance_m", m.distance_m);
    num("paper_distance_m", opt_or_nan(r.case_spec.paper_distance_m));
    num("arrival_time_s", opt_or_nan(m.arrival_time_s));
    num("distance_at_arrival_m", opt_or_nan(m.distance_at_arrival_m));
    num("min_clearance_m", m.min_clearance_m);
    num("peak_rotor_speed_cmd", m.peak_rotor_speed_cmd);
    num("peak_rotor_speed_applied", m.peak_rotor_speed);
    num("saturated_percent", m.saturated_percent);
    num("final_goal_distance_m", m.final_goal_distance_m);
    num("control_steps", static_cast<double>(m.control_steps));
  }

  StructBuilder s;
  s.add("scenario", sc.name);
  s.add("description", sc.description);
  s.add("settings", settings.build("settings"));
  s.add("units", units.build("units"));
  s.add("cases", std::move(cases));
  return s.build("summary");
}

std::string read_string(matvar_t* v) {
  if (!v || v->class_type != MAT_C_CHAR || !v->data) return {};
  std::size_t n = 1;
  for (int i = 0; i < v->rank; ++i) n *= v->dims[i];
  if (v->data_size == 1) return std::string(static_cast<const char*>(v->data), std::min(n, v->nbytes));
  std::string s;  // UTF-16 / wider: keep ASCII code units
  for (std::size_t i = 0; i < n; ++i) {
    unsigned c = 0;
    if (v->data_size == 2) c = static_cast<const std::uint16_t*>(v->data)[i];
    else if (v->data_size == 4) c = static_cast<const std::uint32_t*>(v->data)[i];
    s.push_back(c < 128 ? static_cast<char>(c) : '?');
  }
  return s;
}

MatPtr open_read(const std::string& path) {
  MatPtr m(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!m) throw InputError(fmt::format("{}: cannot open as a .mat file", path));
  return m;
}

}  // namespace

std::vector<std::string> mat_variable_names(const std::vector<sim::RunResult>& runs) {
  std::set<std::string> used = {"summary"};
  std::vector<std::string> out;
  for (const auto& r : runs) {
    std::string v;
    for (char ch : r.case_spec.name)
      v.push_back(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' ? ch : '_');
    if (v.empty() || !std::isalpha(static_cast<unsigned char>(v[0]))) v = "case_" + v;
    if (v.size() > 63) v.resize(63);
    std::string cand = v;
    for (int k = 2; used.count(cand); ++k) {
      const std::string suffix = fmt::format("_{}", k);
      cand = v.substr(0, std::min<std::size_t>(v.size(), 63 - suffix.size())) + suffix;
    }
    used.insert(cand);
    out.push_back(cand);
  }
  return out;
}

void write_results_mat(const std::string& path, const sim::Scenario& sc,
                       const std::vector<sim::RunResult>& runs, int every) {
  // matio opens its file by name: it writes into a fresh directory of awquad's own, and the
  // finished file is moved into place as write_file_atomic does (never through a link).
  if (const std::string kind = detail::unreplaceable_kind(path); !kind.empty())
    throw OutputError(
        fmt::format("{}: is {}; awquad replaces only a regular file there: remove "
                    "it or choose another directory",
                    path, kind));
  const ScratchDir scratch(path);
  const std::string tmp = scratch.path() + "/results.mat";
  const std::vector<std::string> vars = mat_variable_names(runs);
  {
    const std::string header =
        fmt::format("MATLAB 5.0 MAT-file, written by awquad: scenario {}", user_text(sc.name, 60));
    MatPtr mat(Mat_CreateVer(tmp.c_str(), header.c_str(), MAT_FT_MAT5));
    if (!mat) throw OutputError(fmt::format("{}: cannot write: {}", path, std::strerror(errno)));
    for (std::size_t i = 0; i < runs.size(); ++i) {
      VarPtr v = case_struct(vars[i], runs[i].trace, every);
      if (Mat_VarWrite(mat.get(), v.get(), MAT_COMPRESSION_ZLIB) != 0)
        throw OutputError(fmt::format("{}: write failed (variable {})", path, vars[i]));
    }
    VarPtr s = summary_struct(sc, runs, vars, every);
    if (Mat_VarWrite(mat.get(), s.get(), MAT_COMPRESSION_ZLIB) != 0)
      throw OutputError(fmt::format("{}: write failed (variable summary)", path));
    if (Mat_Close(mat.release()) != 0) throw OutputError(fmt::format("{}: close failed", path));
  }
  install_file(tmp, path);
}

std::vector<std::string> mat_variables(const std::string& path) {
  MatPtr mat = open_read(path);
  std::vector<std::string> out;
  while (matvar_t* raw = Mat_VarReadNextInfo(mat.get())) {
    VarPtr v(raw);
    if (v->name) out.emplace_back(v->name);
  }
  return out;
}

sim::Trace read_mat_trace(const std::string& path, const std::string& variable) {
  MatPtr mat = open_read(path);
  VarPtr v(Mat_VarRead(mat.get(), variable.c_str()));
  if (!v) throw InputError(fmt::format("{}: no variable \"{}\"", path, variable));
  if (v->class_type != MAT_C_STRUCT)
    throw InputError(fmt::format("{}: {} is not a struct", path, variable));
  const auto& cols = sim::trace_columns();
  sim::Trace t;
  bool sized = false;
  for (const auto& c : cols) {
    matvar_t* f = Mat_VarGetStructFieldByName(v.get(), c.name, 0);
    if (!f) continue;
    if (f->class_type != MAT_C_DOUBLE || f->isComplex || f->rank != 2 ||
        (f->dims[1] != 1 && f->dims[0] > 1))
      throw InputError(fmt::format("{}: {}.{} is not a real double column vector", path,
                                   variable, c.name));
    const std::size_t n = f->dims[0] * f->dims[1];
    if (!sized) {
      t.assign(n, sim::TraceRow{});
      sized = true;
    } else if (n != t.size()) {
      throw InputError(fmt::format("{}: {}.{} has {} rows, expected {}", path, variable, c.name,
                                   n, t.size()));
    }
    const double* d = static_cast<const double*>(f->data);
    if (n && !d) throw InputError(fmt::format("{}: {}.{} has no data", path, variable, c.name));
    for (std::size_t k = 0; k < n; ++k) t[k].*(c.member) = d[k];
  }
  if (!sized) throw InputError(fmt::format("{}: {} has no trace columns", path, variable));
  return t;
}

std::vector<MatCaseEntry> read_mat_case_index(const std::string& path) {
  MatPtr mat = open_read(path);
  VarPtr s(Mat_VarRead(mat.get(), "summary"));
  if (!s || s->class_type != MAT_C_STRUCT)
    throw InputError(fmt::format("{}: no summary struct", path));
  matvar_t* cases = Mat_VarGetStructFieldByName(s.get(), "cases", 0);
  if (!cases || cases->class_type != MAT_C_STRUCT)
    throw InputError(fmt::format("{}: summary.cases is missing", path));
  const std::size_t n = cases->rank >= 2 ? cases->dims[0] * cases->dims[1] : 0;
  std::vector<MatCaseEntry> out;
  for (std::size_t i = 0; i < n; ++i)
    out.push_back({read_string(Mat_VarGetStructFieldByName(cases, "name", i)),
                   read_string(Mat_VarGetStructFieldByName(cases, "variable", i))});
  return out;
}

}  // namespace awquad::io
