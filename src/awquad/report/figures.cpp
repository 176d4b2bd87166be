#include "awquad/report/figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <thread>

#include "awquad/io/escape.hpp"
#include "awquad/io/input_file.hpp"
#include "awquad/io/outputs.hpp"
#include "awquad/plot/process.hpp"
#include "awquad/report/figure_parts.hpp"
#include "awquad/report/tool_log.hpp"

namespace awquad::report {

namespace {

using fig::Job;
using plot::ProcessSpec;
using plot::run_processes;

std::vector<Job> plan_jobs(const sim::Scenario& sc, const std::vector<sim::RunResult>& runs,
                           const ReportOptions& opt) {
  std::vector<Job> jobs;
  fig::fig2(jobs, sc, runs);
  fig::rotors(jobs, sc, runs, opt);
  fig::tracking(jobs, sc, runs, opt);
  fig::saturation_timeline(jobs, sc, runs);
  fig::regime_timeline(jobs, sc, runs);
  return jobs;
}

std::string tsv_field(std::string s) {
  for (char& c : s)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

std::string gp_quote(const std::string& s) { return io::gnuplot_string(s); }

std::string file_slug(const std::string& name) {
  std::string s;
  for (char c : name)
    s.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' ? c : '_');
  if (s.empty() || s[0] == '.' || s[0] == '-') s = "case_" + s;
  return s;
}

int focus_case(const std::vector<sim::RunResult>& runs) {
  for (int i = static_cast<int>(runs.size()) - 1; i >= 0; --i)
    if (runs[i].case_spec.awc) return i;
  return static_cast<int>(runs.size()) - 1;
}

std::vector<FigureInfo> plan_figures(const sim::Scenario& sc,
                                     const std::vector<sim::RunResult>& runs) {
  std::vector<FigureInfo> out;
  for (const auto& j : plan_jobs(sc, runs, ReportOptions{})) out.push_back(j.info);
  return out;
}

FigureOutcome render_figures(const std::string& fig_dir, const std::string& gnuplot_exe,
                             const sim::Scenario& sc, const std::vector<sim::RunResult>& runs,
                             const ReportOptions& opt) {
  FigureOutcome res;
  io::make_directories(fig_dir);
  const std::vector<Job> jobs = plan_jobs(sc, runs, opt);
  std::set<std::string> written;
  std::vector<ProcessSpec> specs;
  for (const auto& j : jobs) {
    for (const auto& d : j.data)
      if (written.insert(d.first).second) {
        io::write_file_atomic(fig_dir + "/" + d.first, d.second);
        res.files.push_back(d.first);
      }
    const std::string gp = j.info.stem + ".gp";
    io::write_file_atomic(fig_dir + "/" + gp, fig::script_text(j, opt));
    res.files.push_back(gp);
    // Old outputs of this figure go first (every format, not only those requested), so no
    // stale file is left beside the new script and data.
    for (const char* ext : {"png", "svg", "pdf", "log"}) {
      std::error_code ec;
      std::filesystem::remove(fig_dir + "/" + j.info.stem + "." + ext, ec);
    }
    specs.push_back({gnuplot_exe, {gp}, fig_dir, fig_dir + "/" + j.info.stem + ".log"});
  }
  int jobs_n = opt.jobs;
  if (jobs_n <= 0) jobs_n = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 4);
  std::vector<bool> timed_out;
  const std::vector<int> rc =
      specs.empty() ? std::vector<int>{} : run_processes(specs, jobs_n, &timed_out);
  std::string index;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const auto& info = jobs[i].info;
    std::vector<std::string> missing;
    for (auto f : opt.formats) {
      const std::string file = info.stem + "." + extension(f);
      std::error_code ec;
      const auto size = std::filesystem::file_size(fig_dir + "/" + file, ec);
      if (ec || size == 0) {
        missing.push_back(file);
        continue;
      }
      res.files.push_back(file);
      // cairo stamps the time of rendering: reproducible bytes.
      if (f == FigureFormat::Pdf) plot::make_pdf_reproducible(fig_dir + "/" + file);
    }
    const std::string log = fig_dir + "/" + info.stem + ".log";
    if (timed_out[i]) {
      res.warnings.push_back(fmt::format(
          "figure {} failed: gnuplot did not finish within {:g} s and was stopped (raise the "
          "limit with AWQUAD_TOOL_TIMEOUT=SECONDS); see {}{}",
          info.stem, plot::tool_timeout_s(), log, log_tail(log)));
      continue;
    }
    if (rc[i] != 0 || !missing.empty()) {
      res.warnings.push_back(fmt::format(
          "figure {} failed (gnuplot exit status {}{}); see {}{}", info.stem, rc[i],
          missing.empty() ? "" : ", missing " + fmt::format("{}", fmt::join(missing, ", ")), log,
          log_tail(log)));
      continue;
    }
    std::error_code ec;
    if (std::filesystem::file_size(log, ec) == 0 && !ec) std::filesystem::remove(log, ec);
    else if (!ec) res.files.push_back(info.stem + ".log");  // gnuplot warnings
    res.figures.push_back(info);
    index += tsv_field(info.stem) + "\t" + tsv_field(info.title) + "\t" + tsv_field(info.caption) + "\n";
  }
  io::write_file_atomic(fig_dir + "/index.tsv", index);
  res.files.push_back("index.tsv");
  return res;
}

std::vector<FigureInfo> read_figure_index(const std::string& fig_dir) {
  std::vector<FigureInfo> out;
  std::set<std::string> seen;
  // A stem names files in fig_dir: only a plain file name (no '/', no leading '.'), once each,
  // at most kMaxReportFigures of them (a hostile index.tsv must not repeat or reach out).
  const auto add = [&](FigureInfo f) {
    if (f.stem.empty() || f.stem.size() > 200 || f.stem != file_slug(f.stem)) return;
    if (out.size() >= kMaxReportFigures || !seen.insert(f.stem).second) return;
    if (f.title.size() > 4096) f.title.resize(4096);
    if (f.caption.size() > 65536) f.caption.resize(65536);
    out.push_back(std::move(f));
  };
  if (const auto text = io::read_input_file_if_present(fig_dir + "/index.tsv", "figure index",
                                                       kMaxFigureIndexBytes)) {
    std::stringstream in(*text);
    for (std::string line; std::getline(in, line);) {
      if (line.empty()) continue;
      FigureInfo f;
      std::stringstream ss(line);
      std::getline(ss, f.stem, '\t');
      std::getline(ss, f.title, '\t');
      std::getline(ss, f.caption);
      add(std::move(f));
    }
    return out;
  }
  std::error_code ec;
  std::set<std::string> stems;
  for (const auto& e : std::filesystem::directory_iterator(fig_dir, ec)) {
    const auto ext = e.path().extension().string();
    if (ext == ".svg" || ext == ".png") stems.insert(e.path().stem().string());
  }
  for (const auto& s : stems) add({s, s, ""});
  return out;
}

}  // namespace awquad::report
