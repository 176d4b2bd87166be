#include "awquad/study/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace awquad::study {

namespace {
std::string duration_text(double s) {
  if (!std::isfinite(s)) return "?";
  const auto t = static_cast<long>(std::lround(s));
  if (t < 60) return fmt::format("{} s", t);
  if (t < 3600) return fmt::format("{}:{:02} min", t / 60, t % 60);
  return fmt::format("{}:{:02}:{:02} h", t / 3600, (t / 60) % 60, t % 60);
}
}  // namespace

ProgressReporter::ProgressReporter(std::size_t total, std::string what, Mode mode, std::FILE* out,
                                   double line_period_s)
    : total_(total), what_(std::move(what)), mode_(mode), out_(out),
      line_period_s_(line_period_s), t0_(std::chrono::steady_clock::now()) {
  if (mode_ == Mode::Auto) mode_ = isatty(fileno(out_)) ? Mode::Terminal : Mode::Lines;
  if (mode_ != Mode::Off) thread_ = std::thread([this] { loop(); });
}

ProgressReporter::~ProgressReporter() { finish(); }

double ProgressReporter::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

std::string ProgressReporter::status(std::size_t done, std::size_t total, double elapsed_s,
                                     const std::string& what) {
  const double rate = elapsed_s > 0.0 ? static_cast<double>(done) / elapsed_s : 0.0;
  const double pct = total ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0;
  std::string s = fmt::format("{}/{} {} ({:.1f} %), {:.1f} {}/s", done, total, what, pct, rate, what);
  if (done < total)
    s += ", ETA " + (rate > 0.0 ? duration_text(static_cast<double>(total - done) / rate) : "?");
  else
    s += ", took " + duration_text(elapsed_s);
  return s;
}

void ProgressReporter::draw(bool final) {
  const std::size_t d = done();
  const std::string st = status(d, total_, elapsed_s(), what_);
  if (mode_ == Mode::Transient) {
    if (final)
      fmt::print(out_, "\r\x1b[K");
    else
      fmt::print(out_, "\rawquad: {}\x1b[K", status(std::min(d, total_), total_, elapsed_s(), what_));
    std::fflush(out_);
    return;
  }
  if (mode_ == Mode::Terminal) {
    constexpr int width = 30;
    const int filled =
        total_ ? static_cast<int>(width * static_cast<double>(d) / static_cast<double>(total_)) : width;
    fmt::print(out_, "\r[{:#<{}}{:.<{}}] {}\x1b[K{}", "", filled, "", width - filled, st,
               final ? "\n" : "");
  } else {
    fmt::print(out_, "awquad: {}\n", st);
  }
  std::fflush(out_);
}

void ProgressReporter::loop() {
  const auto period = std::chrono::duration<double>(
      mode_ == Mode::Transient ? 0.1 : mode_ == Mode::Terminal ? 0.2 : line_period_s_);
  std::unique_lock<std::mutex> lock(mu_);
  // A transient line appears only for work that takes a while.
  if (mode_ == Mode::Transient && cv_.wait_for(lock, std::chrono::milliseconds(500), [this] { return stop_; }))
    return;
  while (!stop_) {
    if (cv_.wait_for(lock, period, [this] { return stop_; })) break;
    draw(false);
  }
}

void ProgressReporter::finish() {
  {
    const std::lock_guard<std::mutex> lock(mu_);
    if (finished_) return;
    finished_ = true;
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (mode_ != Mode::Off) draw(true);
}

}  // namespace awquad::study
