#include "awquad/io/outputs.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "awquad/control/controller_registry.hpp"
#include "awquad/io/escape.hpp"
#include "awquad/io/trace_files.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"

namespace awquad::io {

void make_directories(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw OutputError(fmt::format("{}: cannot create the directory: {}", dir, ec.message()));
}

int detail::write_and_close(std::FILE* f, const std::string& content) {
  int err = 0;
  if (std::fwrite(content.data(), 1, content.size(), f) != content.size()) err = errno ? errno : EIO;
  if (std::fflush(f) != 0 && !err) err = errno ? errno : EIO;
  if (std::fclose(f) != 0 && !err) err = errno ? errno : EIO;
  return err;
}

namespace {

std::string kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

std::string refusal(const std::string& path, const std::string& kind) {
  return fmt::format(
      "{}: is {}; awquad replaces only a regular file (or a symbolic link, never "
      "followed) there: remove it or choose another name",
      path, kind);
}

/// A fresh file beside `path` (O_CREAT | O_EXCL | O_NOFOLLOW: a name that exists, planted or
/// not, is skipped); its descriptor and name. Throws OutputError.
std::pair<int, std::string> create_temp_beside(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const long pid = static_cast<long>(::getpid());
  int err = 0;
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string tmp = fmt::format("{}.tmp.{}.{}", path, pid, counter.fetch_add(1));
    const int fd =
        ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC | O_NOCTTY, 0666);
    if (fd >= 0) return {fd, std::move(tmp)};
    err = errno;
    if (err != EEXIST) break;
  }
  throw OutputError(fmt::format("{}: cannot write: {}", path, std::strerror(err)));
}

/// Renames the finished `tmp` over `path` (checked again just before); `tmp` is removed on
/// failure. Throws OutputError.
void replace_with(const std::string& tmp, const std::string& path) {
  if (const std::string kind = detail::unreplaceable_kind(path); !kind.empty()) {
    ::unlink(tmp.c_str());
    throw OutputError(refusal(path, kind));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw OutputError(fmt::format("{}: cannot rename into place: {}", path, std::strerror(err)));
  }
}

int write_fd(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return errno ? errno : EIO;
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return 0;
}

}  // namespace

std::string detail::unreplaceable_kind(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return "";  // absent (or unreachable: the write says why)
  if (S_ISREG(st.st_mode) || S_ISLNK(st.st_mode)) return "";
  return kind_of(st.st_mode);
}

void write_file_atomic(const std::string& path, const std::string& content) {
  if (const std::string kind = detail::unreplaceable_kind(path); !kind.empty())
    throw OutputError(refusal(path, kind));
  auto [fd, tmp] = create_temp_beside(path);
  errno = 0;
  int err = write_fd(fd, content.data(), content.size());
  if (::close(fd) != 0 && !err) err = errno ? errno : EIO;
  if (err) {
    ::unlink(tmp.c_str());
    throw OutputError(fmt::format("{}: write failed: {}", path, std::strerror(err)));
  }
  replace_with(tmp, path);
}

void install_file(const std::string& from, const std::string& path) {
  if (const std::string kind = detail::unreplaceable_kind(path); !kind.empty()) {
    ::unlink(from.c_str());
    throw OutputError(refusal(path, kind));
  }
  if (std::rename(from.c_str(), path.c_str()) == 0) return;
  if (errno != EXDEV) {
    const int err = errno;
    ::unlink(from.c_str());
    throw OutputError(fmt::format("{}: cannot move into place: {}", path, std::strerror(err)));
  }
  // Another file system: copy to a fresh file beside path, then rename.
  const int in = ::open(from.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NOCTTY);
  if (in < 0) {
    const int err = errno;
    ::unlink(from.c_str());
    throw OutputError(fmt::format("{}: cannot read: {}", from, std::strerror(err)));
  }
  std::pair<int, std::string> t;
  try {
    t = create_temp_beside(path);
  } catch (...) {
    ::close(in);
    ::unlink(from.c_str());
    throw;
  }
  int err = 0;
  std::vector<char> buf(std::size_t{1} << 20);
  while (!err) {
    const ssize_t n = ::read(in, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) err = errno;
    if (n <= 0) break;
    err = write_fd(t.first, buf.data(), static_cast<std::size_t>(n));
  }
  ::close(in);
  ::unlink(from.c_str());
  if (::close(t.first) != 0 && !err) err = errno ? errno : EIO;
  if (err) {
    ::unlink(t.second.c_str());
    throw OutputError(fmt::format("{}: write failed: {}", path, std::strerror(err)));
  }
  replace_with(t.second, path);
}

void check_output_file_path(const std::string& path, std::string_view option) {
  if (path.empty()) throw InputError(fmt::format("{}: expected a file name, found \"\"", option));
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;  // through a link: what it points to
  if (path.back() == '/' || (exists && S_ISDIR(st.st_mode)))
    throw InputError(fmt::format("{} {}: is a directory; expected a file name (e.g. {}/video.mp4)",
                                 option, path,
                                 path.back() == '/' ? path.substr(0, path.size() - 1) : path));
  if (exists && !S_ISREG(st.st_mode))
    throw InputError(
        fmt::format("{} {}: is {}; awquad writes only a regular file there (it never "
                    "replaces or writes into a special file): choose another file name",
                    option, path, kind_of(st.st_mode)));
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  struct stat pst {};
  if (!parent.empty() && (::stat(parent.c_str(), &pst) != 0 || !S_ISDIR(pst.st_mode)))
    throw InputError(fmt::format("{} {}: the directory {} does not exist; create it first", option,
                                 path, parent.string()));
}

ScratchDir::ScratchDir(const std::string& path) {
  const std::filesystem::path p(path);
  const std::filesystem::path parent = p.parent_path();
  std::string tmpl = (parent / ("." + p.filename().string() + ".awquad-tmp-XXXXXX")).string();
  if (!::mkdtemp(tmpl.data()))
    throw OutputError(fmt::format("{}: cannot write (a scratch directory beside it): {}", path,
                                  std::strerror(errno)));
  path_ = std::move(tmpl);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string trace_csv(const sim::Trace& trace, int every) {
  const auto& cols = sim::trace_columns();
  std::string s;
  for (std::size_t c = 0; c < cols.size(); ++c) s += (c ? "," : "") + std::string(cols[c].name);
  s += '\n';
  const std::size_t step = static_cast<std::size_t>(std::max(every, 1));
  char line[(kMaxDoubleChars + 1) * 128];
  static_assert(sizeof(sim::TraceRow) / sizeof(double) <= 128, "the line buffer holds a row");
  for (std::size_t k = 0; k < trace.size(); ++k) {
    if (k % step != 0 && k + 1 != trace.size()) continue;
    const sim::TraceRow& r = trace[k];
    char* p = line;
    for (std::size_t c = 0; c < cols.size(); ++c) {
      if (c) *p++ = ',';
      p = append_double(p, r.*(cols[c].member));
    }
    *p++ = '\n';
    s.append(line, p);
  }
  return s;
}

sim::Trace parse_trace_csv(const std::string& text, const std::string& source) {
  const auto& cols = sim::trace_columns();
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw InputError(fmt::format("{}: empty file", source));
  std::vector<double sim::TraceRow::*> members;
  std::stringstream hs(line);
  std::string name;
  while (std::getline(hs, name, ',')) {
    double sim::TraceRow::*m = nullptr;
    for (const auto& c : cols)
      if (name == c.name) m = c.member;
    if (!m) throw InputError(fmt::format("{}:1: unknown column \"{}\"", source, name));
    members.push_back(m);
  }
  sim::Trace t;
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    sim::TraceRow r{};
    std::size_t pos = 0;
    for (std::size_t c = 0; c < members.size(); ++c) {
      if (pos >= line.size() && c > 0)
        throw InputError(fmt::format("{}:{}: the row has {} of the header's {} columns (a "
                                     "truncated file?)",
                                     source, lineno, c, members.size()));
      const std::size_t end = line.find(',', pos);
      const std::string cell = line.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
      char* stop = nullptr;
      r.*(members[c]) = std::strtod(cell.c_str(), &stop);
      if (stop == cell.c_str())
        throw InputError(fmt::format("{}:{}: column {}: expected a number, found \"{}\"", source,
                                     lineno, c + 1, user_text(cell)));
      pos = end == std::string::npos ? line.size() : end + 1;
    }
    t.push_back(r);
  }
  return t;
}

std::string settings_line(const sim::Scenario& sc) {
  const auto& c = sc.controller;
  if (sc.controller_choice.kind != control::kPaperControllerKind) {
    // Another controller flies: its kind and resolved parameters, not the paper's gains.
    std::string params;
    const PartParams resolved = sc.controller_params();
    for (const auto& [key, value] : resolved.values())
      params += fmt::format("{}{}={}", params.empty() ? "" : ", ", key, value);
    return fmt::format("controller {} ({}), control {} Hz, dt {} s", sc.controller_choice.kind,
                       params.empty() ? "no parameters" : params, sc.simulation.control_rate_hz,
                       sc.simulation.dt_s);
  }
  std::string s = fmt::format(
      "derivatives={}{}, awc_loop={}, reference model {}th order pole {} rad/s, control {} Hz, dt {} s, "
      "gains from {}: K_omega=({}, {}, {}), K_a=({}, {}, {}), K_w={}, K_abar={}",
      control::to_string(c.derivatives),
      c.derivatives == control::AttitudeDerivatives::Analytic
          ? fmt::format(" (model thrust: {})", control::to_string(c.model_thrust))
          : fmt::format(" (wn {} rad/s, zeta {})", c.command_filter_wn, c.command_filter_zeta),
      control::to_string(c.awc_loop), c.reference_order, c.reference_pole,
      sc.simulation.control_rate_hz, sc.simulation.dt_s,
      sc.gain_design.source == sim::GainSource::Design ? "the LMI design (awquad design)"
                                                       : "the scenario",
      c.gains.K_omega.x(), c.gains.K_omega.y(),
      c.gains.K_omega.z(), c.gains.K_a.x(), c.gains.K_a.y(), c.gains.K_a.z(), c.gains.K_w,
      c.gains.K_abar);
  return s;
}

namespace {
std::string opt_num(const std::optional<double>& v, const char* fmtspec = "{:.3f}") {
  return v ? fmt::format(fmt::runtime(fmtspec), *v) : std::string("none");
}
std::string json_num(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "null"; }
std::string json_opt(const std::optional<double>& v) { return v ? json_num(*v) : "null"; }
}  // namespace

bool compares_with_paper(const std::vector<sim::RunResult>& runs) {
  return std::all_of(runs.begin(), runs.end(),
                     [](const sim::RunResult& r) { return r.metrics.paper_controller; }) &&
         std::any_of(runs.begin(), runs.end(),
                     [](const sim::RunResult& r) { return r.case_spec.paper_distance_m.has_value(); });
}

control::AntiWindup antiwindup_applied(const sim::RunResult& r) {
  return r.metrics.antiwindup.value_or(r.case_spec.antiwindup_scheme());
}

std::string awc_applied_text(const sim::RunResult& r) {
  const control::AntiWindup a = antiwindup_applied(r);
  if (r.case_spec.antiwindup ||
      (a != control::AntiWindup::None && a != control::AntiWindup::StaticAwc))
    return control::antiwindup_name(a);
  return a == control::AntiWindup::StaticAwc ? "yes" : "no";
}

std::string table_markdown(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs) {
  const bool paper = compares_with_paper(runs);
  std::string s = paper ? fmt::format("## Table I: distance travelled ({})\n\n", markdown_cell(sc.name))
                        : fmt::format("## {}: distance travelled\n\n", markdown_cell(sc.name));
  s += fmt::format("| case | saturation | allocation | AWC | distance [m] | {}outcome | arrival [s] | "
                   "min clearance [m] | peak rotor [rad/s] | rotor saturated [% time] | Remark 1/2 "
                   "[% time] | online cond. failed |\n",
                   paper ? "paper [m] | " : "");
  s += fmt::format("|---|---|---|---|---:|{}---|---:|---:|---:|---:|---:|---|\n", paper ? "---:|" : "");
  for (const auto& r : runs) {
    const auto& m = r.metrics;
    const auto& rg = m.regimes;
    const double T_run = std::max(m.end_time_s, 1e-12);
    // The Remark 1/2 figures are the paper controller's (its beta, e_w, e_omega): "-" for another.
    const std::string failed =
        !m.paper_controller ? std::string("-")
        : rg.online_ever_failed()
            ? fmt::format("yes, from {:.3f} s", *rg.first_online_failure_s)
            : std::string("no");
    const std::string remark = m.paper_controller
                                   ? fmt::format("{:.2f}", 100.0 * rg.any_remark_s / T_run)
                                   : std::string("-");
    s += fmt::format("| {} | {} | {} | {} | {:.4f} | {}{} | {} | {:.3f} | {:.1f} | {:.1f} | {} | {} "
                     "|\n",
                     markdown_cell(r.case_spec.name), r.case_spec.saturation ? "yes" : "no",
                     r.case_spec.saturation
                         ? r.case_spec.allocation
                         : std::string("-"),
                     awc_applied_text(r),
                     m.distance_m,
                     paper ? opt_num(r.case_spec.paper_distance_m, "{:.4f}") + " | " : std::string(),
                     std::string(sim::to_string(m.outcome)) +
                         (m.outcome == sim::Outcome::Arrived || m.outcome == sim::Outcome::Timeout
                              ? ""
                              : fmt::format(" at {:.3f} s", m.end_time_s)),
                     opt_num(m.arrival_time_s), m.min_clearance_m, m.peak_rotor_speed_cmd,
                     m.saturated_percent, remark, failed);
  }
  s += fmt::format("\nSettings: {}.\n", settings_line(sc));
  s += "Distance is the integral of |v| over the whole run; peak rotor is the largest commanded "
       "rotor speed (case 1 applies it unclipped). Remark 1/2: share of the run in which some "
       "channel (T, tau1..3) is saturated with the sector condition (16)/(34) failing, which "
       "the paper assumes never happens; online cond. failed: whether the online condition "
       "(25)-(26) / (43)-(44) then failed (docs/design.md)";
  const bool all_paper = std::all_of(runs.begin(), runs.end(), [](const sim::RunResult& r) {
    return r.metrics.paper_controller;
  });
  s += all_paper ? ".\n"
           : "; both are figures of the paper's controller, \"-\" for another.\n";
  return s;
}

std::string table_csv(const std::vector<sim::RunResult>& runs) {
  const bool paper = compares_with_paper(runs);
  std::string s =
      "case,saturation,awc,distance_m,paper_distance_m,outcome,end_time_s,arrival_time_s,"
      "distance_at_arrival_m,min_clearance_m,peak_rotor_speed_cmd,peak_rotor_speed_applied,"
      "saturated_percent,final_goal_distance_m,remark_time_s,online_ever_failed\n";
  for (const auto& r : runs) {
    const auto& m = r.metrics;
    const auto opt = [](const std::optional<double>& v) { return v ? fmt::format("{}", *v) : ""; };
    s += csv_line({r.case_spec.name, r.case_spec.saturation ? "1" : "0",
                   antiwindup_applied(r) != control::AntiWindup::None ? "1" : "0",
                   fmt::format("{}", m.distance_m), paper ? opt(r.case_spec.paper_distance_m) : "",
                   sim::to_string(m.outcome), fmt::format("{}", m.end_time_s),
                   opt(m.arrival_time_s), opt(m.distance_at_arrival_m),
                   fmt::format("{}", m.min_clearance_m), fmt::format("{}", m.peak_rotor_speed_cmd),
                   fmt::format("{}", m.peak_rotor_speed), fmt::format("{}", m.saturated_percent),
                   fmt::format("{}", m.final_goal_distance_m),
                   m.paper_controller ? fmt::format("{}", m.regimes.any_remark_s) : "",
                   !m.paper_controller ? "" : m.regimes.online_ever_failed() ? "1" : "0"});
  }
  return s;
}

std::string summary_json(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs) {
  const auto& c = sc.controller;
  const bool paper = compares_with_paper(runs);
  std::string s = "{\n";
  s += fmt::format("  \"scenario\": {},\n", json_string(sc.name));
  s += "  \"settings\": {\n";
  s += fmt::format("    \"controller\": {},\n", json_string(sc.controller_choice.kind));
  s += fmt::format("    \"derivatives\": {},\n", json_string(control::to_string(c.derivatives)));
  s += fmt::format("    \"model_thrust\": {},\n", json_string(control::to_string(c.model_thrust)));
  s += fmt::format("    \"awc_loop\": {},\n", json_string(control::to_string(c.awc_loop)));
  s += fmt::format("    \"gains_source\": {},\n",
                   json_string(sc.gain_design.source == sim::GainSource::Design ? "design" : "scenario"));
  s += fmt::format("    \"measured_acceleration\": {},\n", c.measured_acceleration);
  s += fmt::format("    \"reference_order\": {},\n    \"reference_pole\": {},\n", c.reference_order,
                   json_num(c.reference_pole));
  s += fmt::format("    \"control_rate_hz\": {},\n    \"dt\": {},\n    \"duration\": {},\n",
                   json_num(sc.simulation.control_rate_hz), json_num(sc.simulation.dt_s),
                   json_num(sc.simulation.duration_s));
  const auto& g = c.gains;
  s += fmt::format(
      "    \"gains\": {{\"K_omega\": [{}, {}, {}], \"K_a\": [{}, {}, {}], \"K_w\": {}, \"K_abar\": "
      "{}, \"K_u\": {}, \"K_v\": {}, \"K_Phi\": [{}, {}, {}]}}\n",
      g.K_omega.x(), g.K_omega.y(), g.K_omega.z(), g.K_a.x(), g.K_a.y(), g.K_a.z(), g.K_w,
      g.K_abar, g.K_u, g.K_v, g.K_Phi.x(), g.K_Phi.y(), g.K_Phi.z());
  s += "  },\n  \"cases\": [\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& r = runs[i];
    const auto& m = r.metrics;
    s += "    {\n";
    s += fmt::format("      \"name\": {},\n      \"saturation\": {},\n      \"awc\": {},\n",
                     json_string(r.case_spec.name), r.case_spec.saturation,
                     antiwindup_applied(r) != control::AntiWindup::None);
    s += fmt::format("      \"allocation\": {},\n",
                     json_string(r.case_spec.allocation));
    if (r.case_spec.antiwindup)  // only when the case names a scheme (docs/antiwindup.md)
      s += fmt::format("      \"antiwindup\": {},\n",
                       json_string(control::antiwindup_name(antiwindup_applied(r))));
    s += fmt::format("      \"outcome\": {},\n      \"end_time_s\": {},\n",
                     json_string(sim::to_string(m.outcome)), json_num(m.end_time_s));
    s += fmt::format("      \"distance_m\": {},\n      \"paper_distance_m\": {},\n",
                     json_num(m.distance_m),
                     paper ? json_opt(r.case_spec.paper_distance_m) : std::string("null"));
    s += fmt::format("      \"arrival_time_s\": {},\n      \"distance_at_arrival_m\": {},\n",
                     json_opt(m.arrival_time_s), json_opt(m.distance_at_arrival_m));
    s += fmt::format("      \"min_clearance_m\": {},\n", json_num(m.min_clearance_m));
    s += fmt::format("      \"peak_rotor_speed_cmd\": {},\n      \"peak_rotor_speed_applied\": {},\n",
                     json_num(m.peak_rotor_speed_cmd), json_num(m.peak_rotor_speed));
    s += fmt::format("      \"saturated_percent\": {},\n      \"final_goal_distance_m\": {},\n",
                     json_num(m.saturated_percent), json_num(m.final_goal_distance_m));
    s += fmt::format("      \"control_steps\": {},\n", m.control_steps);
    const auto& rg = m.regimes;
    auto arr = [](const std::array<double, 4>& a) {
      return fmt::format("[{}, {}, {}, {}]", a[0], a[1], a[2], a[3]);
    };
    s += fmt::format(
        "      \"regimes\": {{\"channels\": [\"T\", \"tau1\", \"tau2\", \"tau3\"], "
        "\"unsaturated_s\": {}, \"sector_s\": {}, \"remark_s\": {}, \"online_failed_s\": {}, "
        "\"any_remark_s\": {}, \"first_remark_s\": {}, \"online_ever_failed\": {}, "
        "\"first_online_failure_s\": {}}}\n",
        arr(rg.unsaturated_s), arr(rg.sector_s), arr(rg.remark_s), arr(rg.online_failed_s),
        json_num(rg.any_remark_s), json_opt(rg.first_remark_s), rg.online_ever_failed(),
        json_opt(rg.first_online_failure_s));
    s += fmt::format("    }}{}\n", i + 1 < runs.size() ? "," : "");
  }
  s += "  ]\n}\n";
  return s;
}

namespace {
std::string lmi_json(const design::LmiDesign& d, const char* eq) {
  return fmt::format(
      "{{\"equation\": {}, \"status\": {}, \"solver_phase\": {}, \"K_omega\": {}, \"Y\": {}, "
      "\"V\": {}, \"K_awc\": {}, \"W\": {}, \"eigenvalues\": [{}, {}], \"face_residual\": {}, "
      "\"determinant\": {}}}",
      json_string(eq), json_string(design::to_string(d.result.status)), json_string(d.result.solver_phase),
      json_num(d.K_omega), json_num(d.Y), json_num(d.V), json_num(d.K_a), json_num(d.W),
      json_num(d.eigenvalues[0]), json_num(d.eigenvalues[1]), json_num(d.face_residual),
      json_num(d.determinant));
}
}  // namespace

std::string design_json(const design::GainDesignReport& r, double mass_kg) {
  return fmt::format(
      "{{\n  \"status\": {},\n  \"mass_kg\": {},\n  \"K_omega_i\": [{}, {}, {}],\n  \"K_a_i\": "
      "[{}, {}, {}],\n  \"K_omega_z\": {},\n  \"K_abar\": {},\n  \"W_attitude\": {},\n  "
      "\"W_thrust\": {},\n  \"attitude_lmi21\": {},\n  \"thrust_lmi40\": {},\n  \"structure\": "
      "{},\n  \"message\": {}\n}}\n",
      json_string(design::to_string(r.status)), json_num(mass_kg), r.K_omega_i[0], r.K_omega_i[1],
      r.K_omega_i[2], r.K_a_i[0], r.K_a_i[1], r.K_a_i[2], json_num(r.K_omega_z),
      json_num(r.K_abar), json_num(r.W_attitude), json_num(r.W_thrust),
      lmi_json(r.attitude, "(21)"), lmi_json(r.thrust, "(40)"), json_string(r.structure),
      json_string(r.message));
}

std::string design_text(const design::GainDesignReport& r, double mass_kg) {
  auto one = [](const design::LmiDesign& d, const char* name, const char* face) {
    return fmt::format(
        "{}: {} (SDPA {}), K_omega = {:.10g}, Y = {:.10g}, V = {:.10g}, K_awc = Y/V = {:.10g}, "
        "W = 1/V = {:.10g}\n  eigenvalues at the solution: {:.3e}, {:.3e}; face residual {} = "
        "{:.3e}\n",
        name, design::to_string(d.result.status), d.result.solver_phase, d.K_omega, d.Y, d.V,
        d.K_a, d.W, d.eigenvalues[0], d.eigenvalues[1], face, d.face_residual);
  };
  std::string s = fmt::format("Gain design, LMIs (21) and (40), m = {} kg: {}\n", mass_kg,
                              design::to_string(r.status));
  s += one(r.attitude, "LMI (21), attitude (same for i = 1, 2, 3)", "Y + V - K_omega");
  s += one(r.thrust, "LMI (40), thrust (z channel)", "Yhat + Vhat - m^2 K_omega");
  s += fmt::format("Gains: K_omega_i = {:.10g}, K_a_i = {:.10g}, K_omega(z) = {:.10g}, K_abar = {:.10g}\n",
                   r.K_omega_i[0], r.K_a_i[0], r.K_omega_z, r.K_abar);
  s += "Structure: " + r.structure + "\n";
  if (!r.message.empty()) s += r.message + "\n";
  return s;
}

}  // namespace awquad::io
