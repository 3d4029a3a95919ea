// Deterministic static-partition parallel loop shared by the stages that use threads (alignment,
// isotropic relaxation). f(i) for i in [0, n) is called exactly once; each thread gets one
// contiguous range, so a loop whose iterations write disjoint data gives the same result for any
// thread count. threads <= 1 or small n: a plain loop on the calling thread.
#pragma once

#include <algorithm>
#include <thread>
#include <vector>

namespace qc {

/// threads = 0: all hardware threads (at least 1).
inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

template <class F>
void parallel_for(int threads, int n, const F& f) {
  if (threads <= 1 || n < 256) {
    for (int i = 0; i < n; ++i) f(i);
    return;
  }
  const int t = std::min(threads, n / 128 + 1);
  std::vector<std::thread> pool;
  pool.reserve(t);
  for (int k = 0; k < t; ++k) {
    const int lo = static_cast<int>(static_cast<long long>(n) * k / t);
    const int hi = static_cast<int>(static_cast<long long>(n) * (k + 1) / t);
    pool.emplace_back([lo, hi, &f] {
      for (int i = lo; i < hi; ++i) f(i);
    });
  }
  for (auto& th : pool) th.join();
}

}  // namespace qc
