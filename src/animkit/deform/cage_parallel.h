#pragma once
// Splits [0, n) into contiguous ranges over std::threads (the calling thread takes the first).
// Internal to the cage deformers: each range writes its own rows, so nothing is shared.
#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace animkit::detail {

/// threads <= 0: one per hardware thread. Ranges smaller than `min_per_thread` are not split.
template <class Fn>
void parallel_ranges(size_t n, int threads, size_t min_per_thread, Fn&& fn) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::min<size_t>(threads, std::max<size_t>(1, n / std::max<size_t>(1, min_per_thread))));
  if (threads <= 1) {
    if (n) fn(size_t(0), n);
    return;
  }
  const size_t chunk = (n + threads - 1) / threads;
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i)
    pool.emplace_back([&, i] {
      const size_t b = std::min(n, i * chunk), e = std::min(n, (i + 1) * chunk);
      if (b < e) fn(b, e);
    });
  fn(size_t(0), std::min(n, chunk));
  for (auto& t : pool) t.join();
}

}  // namespace animkit::detail
