#pragma once
/// @file Progress of a long job on stderr: a redrawn bar on a terminal (done/total, rate, ETA),
/// plain periodic lines otherwise (logs of batch jobs).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>

namespace awquad::study {

class ProgressReporter {
 public:
  /// Transient: a status line on a terminal, redrawn at most 10 times a second from 0.5 s on,
  /// and erased at finish() (for paper/run/compare, whose output follows on stdout).
  enum class Mode { Auto, Terminal, Lines, Off, Transient };
  /// Starts reporting `total` units of work on `out` (Auto: Terminal when out is a tty).
  /// `line_period_s`: the interval between plain lines.
  ProgressReporter(std::size_t total, std::string what, Mode mode = Mode::Auto,
                   std::FILE* out = stderr, double line_period_s = 10.0);
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  /// One unit done (thread-safe, lock-free).
  void tick() { done_.fetch_add(1, std::memory_order_relaxed); }
  /// The counter of units done, for work that counts itself (sim::RunOptions::steps_done).
  std::atomic<std::size_t>& counter() { return done_; }
  /// Stops the reporter and prints the final line.
  void finish();
  std::size_t done() const { return done_.load(std::memory_order_relaxed); }
  /// Seconds since the start.
  double elapsed_s() const;

  /// The status text: "45/93 runs (48.4 %), 12.3 runs/s, ETA 4 s".
  static std::string status(std::size_t done, std::size_t total, double elapsed_s,
                            const std::string& what);

 private:
  void loop();
  void draw(bool final);
  std::size_t total_;
  std::string what_;
  Mode mode_;
  std::FILE* out_;
  double line_period_s_;
  std::chrono::steady_clock::time_point t0_;
  std::atomic<std::size_t> done_{0};
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  bool finished_ = false;
  std::thread thread_;
};

}  // namespace awquad::study
