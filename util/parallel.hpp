#pragma once
// Data-parallel loops on the CPU: the CPU-side stages (descriptors, k-means, training)
// split independent work (rows, samples) across threads with this, and nothing else.

#include <algorithm>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace matchboost {

// Number of worker threads: hardware concurrency, at least 1.
inline unsigned worker_count() { return std::max(1u, std::thread::hardware_concurrency()); }

// Calls body(i) for every i in [begin, end), split into contiguous blocks, one per
// worker thread. body must be safe to run concurrently for distinct i. The first
// exception thrown by any worker is rethrown here after all workers finished.
template <typename Body>
void parallel_for(std::ptrdiff_t begin, std::ptrdiff_t end, Body&& body) {
  const std::ptrdiff_t n = end - begin;
  if (n <= 0) return;
  const auto workers = static_cast<std::ptrdiff_t>(std::min<std::size_t>(worker_count(), static_cast<std::size_t>(n)));
  if (workers == 1) {
    for (std::ptrdiff_t i = begin; i < end; ++i) body(i);
    return;
  }
  std::exception_ptr failure;
  std::mutex failure_mutex;
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(workers));
  for (std::ptrdiff_t w = 0; w < workers; ++w) {
    const std::ptrdiff_t lo = begin + n * w / workers, hi = begin + n * (w + 1) / workers;
    threads.emplace_back([&, lo, hi] {
      try {
        for (std::ptrdiff_t i = lo; i < hi; ++i) body(i);
      } catch (...) {
        std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace matchboost
