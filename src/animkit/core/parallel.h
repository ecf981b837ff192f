#pragma once
// One way to spread independent work over threads, with one meaning of `threads`:
// 0 (or less) = one per hardware thread; at most limits::kMaxThreads. The calling thread takes
// the first range. A thread that cannot be started (the system's limit) does not fail the job:
// its range runs on the calling thread instead.
#include <algorithm>
#include <cstddef>
#include <system_error>
#include <thread>
#include <vector>

#include "animkit/core/limits.h"

namespace animkit {

/// The number of threads `threads` means: hardware threads for <= 0, capped at kMaxThreads.
inline int resolve_thread_count(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::min(threads, limits::kMaxThreads);
}

/// Splits [0, n) into at most `threads` contiguous ranges of at least `min_per_thread` items
/// and calls fn(begin, end) for each, concurrently. fn must not throw across ranges' shared
/// state; the first exception (from any range) is rethrown after every range finished.
template <class Fn>
void parallel_ranges(size_t n, int threads, size_t min_per_thread, Fn&& fn) {
  threads = resolve_thread_count(threads);
  threads = static_cast<int>(std::min<size_t>(static_cast<size_t>(threads), std::max<size_t>(1, n / std::max<size_t>(1, min_per_thread))));
  if (threads <= 1) {
    if (n) fn(size_t(0), n);
    return;
  }
  const size_t chunk = (n + threads - 1) / threads;
  std::vector<std::exception_ptr> errors(static_cast<size_t>(threads));
  auto run = [&](int i) {
    const size_t b = std::min(n, i * chunk), e = std::min(n, (i + 1) * chunk);
    if (b >= e) return;
    try {
      fn(b, e);
    } catch (...) {
      errors[static_cast<size_t>(i)] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<size_t>(threads));
  int started = 1;
  for (; started < threads; ++started) {
    try {
      pool.emplace_back(run, started);
    } catch (const std::system_error&) {
      break;  // no more threads to be had: the rest runs here
    }
  }
  run(0);
  for (int i = started; i < threads; ++i) run(i);
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace animkit
