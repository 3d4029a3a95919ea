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

/// Σ f(i) for i in [0, n), bit-identical for any thread count: the range is cut into fixed
/// chunks of `chunk` indices (not one range per thread), each chunk is summed in index order and
/// the chunk sums are added in chunk order. f returns a value of type T (double, or a small
/// struct with operator+=).
template <class T, class F>
T parallel_sum(int threads, int n, const F& f, int chunk = 4096) {
  const int chunks = n > 0 ? (n + chunk - 1) / chunk : 0;
  std::vector<T> part(chunks, T{});
  auto run = [&](int c) {
    T s{};
    const int hi = std::min(n, (c + 1) * chunk);
    for (int i = c * chunk; i < hi; ++i) s += f(i);
    part[c] = s;
  };
  const int t = std::min(threads, chunks);
  if (t <= 1) {
    for (int c = 0; c < chunks; ++c) run(c);
  } else {
    std::vector<std::thread> pool;
    pool.reserve(t);
    for (int k = 0; k < t; ++k)
      pool.emplace_back([k, t, chunks, &run] {
        for (int c = chunks * k / t; c < chunks * (k + 1) / t; ++c) run(c);
      });
    for (auto& th : pool) th.join();
  }
  T total{};
  for (const T& s : part) total += s;
  return total;
}

}  // namespace qc
