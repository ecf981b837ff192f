#pragma once
// One way to spread independent work over threads, with one meaning of `threads`:
// 0 (or less) = one per hardware thread; at most limits::kMaxThreads. The calling thread takes
// the first range. A thread that cannot be started (the system's limit) does not fail the job:
// its range runs on the calling thread instead.
#include <algorithm>
#include <atomic>
#include <functional>
#include <barrier>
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

namespace detail {
/// Starts fn(i) on a new thread for i = 1, 2, … < count until the system refuses a thread;
/// returns the first index no thread took (count when every thread started).
template <class Fn>
int start_workers(int count, Fn& fn, std::vector<std::thread>& pool) {
  pool.reserve(static_cast<size_t>(count));
  int i = 1;
  for (; i < count; ++i) {
    try {
      pool.emplace_back(std::ref(fn), i);
    } catch (const std::system_error&) {
      break;  // no more threads to be had: the rest runs on the calling thread
    }
  }
  return i;
}
}  // namespace detail

/// Splits [0, n) into at most `threads` contiguous ranges of at least `min_per_thread` items
/// and calls fn(begin, end) for each, concurrently. fn must not throw across ranges' shared
/// state; the first exception (from any range) is rethrown after every range finished.
template <class Fn>
void parallel_ranges(size_t n, int threads, size_t min_per_thread, Fn&& fn) {
  threads = resolve_thread_count(threads);
  threads = static_cast<int>(
      std::min<size_t>(static_cast<size_t>(threads), std::max<size_t>(1, n / std::max<size_t>(1, min_per_thread))));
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
  const int started = detail::start_workers(threads, run, pool);
  run(0);
  for (int i = started; i < threads; ++i) run(i);
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

/// Two phases over the same ranges with one set of threads: every range is checked
/// (check(begin, end) → bool), all threads meet, and only if every check passed is every range
/// run (run(begin, end)). For jobs that must be validated in full before any output is written,
/// without paying the thread start-up twice. Returns whether the checks passed. check and run
/// must not throw.
template <class Check, class Run>
bool parallel_check_then_run(size_t n, int threads, size_t min_per_thread, Check&& check, Run&& run) {
  threads = resolve_thread_count(threads);
  threads = static_cast<int>(
      std::min<size_t>(static_cast<size_t>(threads), std::max<size_t>(1, n / std::max<size_t>(1, min_per_thread))));
  if (threads <= 1) {
    if (!n) return true;
    if (!check(size_t(0), n)) return false;
    run(size_t(0), n);
    return true;
  }
  const size_t chunk = (n + threads - 1) / threads;
  auto range = [&](int i) { return std::pair<size_t, size_t>{std::min(n, i * chunk), std::min(n, (i + 1) * chunk)}; };
  std::atomic<bool> bad{false};
  std::barrier<> meet(threads);
  auto worker = [&](int i) {
    const auto [b, e] = range(i);
    if (b < e && !check(b, e)) bad.store(true, std::memory_order_relaxed);
    meet.arrive_and_wait();
    if (b < e && !bad.load(std::memory_order_relaxed)) run(b, e);
  };
  std::vector<std::thread> pool;
  const int started = detail::start_workers(threads, worker, pool);
  // The calling thread checks its range and those no thread took, then meets the others (the
  // ranges without a thread leave the barrier's count).
  for (int i = started; i < threads; ++i) {
    const auto [b, e] = range(i);
    if (b < e && !check(b, e)) bad.store(true, std::memory_order_relaxed);
    (void)meet.arrive_and_drop();
  }
  worker(0);
  if (!bad.load(std::memory_order_relaxed))
    for (int i = started; i < threads; ++i) {
      const auto [b, e] = range(i);
      if (b < e) run(b, e);
    }
  for (auto& t : pool) t.join();
  return !bad.load();
}

}  // namespace animkit
