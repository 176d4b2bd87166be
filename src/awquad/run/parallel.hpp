#pragma once
/// @file The threads that run cases: a oneTBB task arena of at most `jobs` threads, whatever
/// the number of runs (paper/run/compare, the Python module's runs, the sweeps).
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <cstddef>

namespace awquad::run {

/// The threads of a run: `jobs`, or all cores for jobs <= 0.
inline int thread_count(int jobs) { return jobs > 0 ? jobs : tbb::info::default_concurrency(); }

/// Calls f(i) for i in [0, n) on at most thread_count(jobs) threads, one run per task. An
/// exception from f cancels the runs not started and is rethrown here.
template <class F>
void parallel_runs(int jobs, std::size_t n, F&& f) {
  tbb::task_arena arena(thread_count(jobs));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) f(i);
    });
  });
}

}  // namespace awquad::run
