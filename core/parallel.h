// Deterministic parallel loops shared by the stages that use threads (alignment, isotropic
// relaxation, orthogonalization). f(i) for i in [0, n) is called exactly once, on some thread
// (contiguous chunks handed out to whichever thread is free), so a loop whose iterations write
// disjoint data gives the same result for any thread count and any assignment. threads <= 1 or
// small n: a plain loop on the calling thread. The threads are persistent workers
// (detail::WorkerPool); the calling thread takes part. parallel_sum adds in fixed chunks;
// greedy_colour_classes gives the colour classes of Gauss-Seidel sweeps run class by class.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <sys/types.h>
#include <unistd.h>
#include <thread>
#include <vector>

namespace qc {

/// threads = 0: all hardware threads (at least 1).
inline int resolve_threads(int threads) {
  if (threads > 0) return threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

namespace detail {

/// Persistent worker threads for parallel_for / parallel_sum. Starting std::threads for every
/// loop costs tens of microseconds a loop, and the alignment runs about 20 loops per iteration. run(t, job) calls job(k) for k in [0, t) — k = 0 on the calling thread, the others
/// on workers — and returns when all are done; an exception of a job is rethrown to the caller.
/// One caller at a time: a second concurrent caller (another thread of the application, or a
/// loop nested in a job) gets false and runs the loop itself. So does a child process forked
/// after the workers started (Python multiprocessing, a DCC's job runner): it has none of them.
class WorkerPool {
 public:
  static WorkerPool& instance() {
    static WorkerPool pool;
    return pool;
  }

  bool run(int t, const std::function<void(int)>& job) {
    if (::getpid() != owner_) return false;
    bool expected = false;  // an atomic flag, not a mutex: a nested call comes from the owner
    if (!busy_.compare_exchange_strong(expected, true)) return false;
    struct Release {
      std::atomic<bool>& flag;
      ~Release() { flag.store(false); }
    } release{busy_};
    {
      std::lock_guard<std::mutex> lk(m_);
      while (static_cast<int>(workers_.size()) < t - 1) {
        const int id = static_cast<int>(workers_.size()) + 1;
        workers_.emplace_back([this, id] { loop(id); });
        spin_.store(static_cast<unsigned>(workers_.size()) + 1 <= std::max(1u, std::thread::hardware_concurrency()));
      }
    }
    // Publish the job, then the new generation with the task count packed in (a worker that is
    // needed reads job_ only after it sees that generation; the caller does not write job_ again
    // before every needed worker is done).
    job_ = &job;
    error_ = nullptr;
    pending_.store(t - 1);
    ticket_.store(((ticket_.load() >> 16) + 1) << 16 | static_cast<std::uint64_t>(t));
    if (sleepers_.load() > 0) {
      std::lock_guard<std::mutex> lk(m_);
      wake_.notify_all();
    }
    std::exception_ptr mine;
    try {
      job(0);
    } catch (...) {
      mine = std::current_exception();
    }
    if (!spin_until([this] { return pending_.load(std::memory_order_acquire) == 0; })) {
      std::unique_lock<std::mutex> lk(m_);
      done_.wait(lk, [this] { return pending_.load() == 0; });
    }
    job_ = nullptr;
    if (mine) std::rethrow_exception(mine);
    if (error_) std::rethrow_exception(error_);
    return true;
  }

  ~WorkerPool() {
    if (::getpid() != owner_) {  // a forked child: the workers are the parent's; never join them
      new std::vector<std::thread>(std::move(workers_));  // (deliberately leaked)
      return;
    }
    {
      std::lock_guard<std::mutex> lk(m_);
      stop_.store(true);
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
  }

 private:
  // A worker waiting for the next loop, and the caller waiting for the workers, first poll for up
  // to kSpinMicros before they sleep on a condition variable: waking a sleeping thread costs
  // several times a poll (an idle vCPU is halted), and the alignment runs ~16 loops an iteration,
  // most of them back to back. The poll yields the CPU between checks (other runnable threads, of
  // this process or another, go first), and it is off when the pool has more threads than the
  // hardware (polling threads then delay the working ones).
  static constexpr int kSpinMicros = 100;
  template <class Pred>
  bool spin_until(const Pred& done) const {
    if (!spin_.load(std::memory_order_relaxed)) return done();
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(kSpinMicros);
    for (;;) {
      if (done()) return true;
      std::this_thread::yield();
      if (std::chrono::steady_clock::now() > until) return done();
    }
  }

  void loop(int id) {
    std::uint64_t seen = 0;
    for (;;) {
      auto fresh = [&] { return stop_.load() || ticket_.load() != seen; };
      if (!spin_until(fresh)) {
        std::unique_lock<std::mutex> lk(m_);
        sleepers_.fetch_add(1);
        wake_.wait(lk, fresh);
        sleepers_.fetch_sub(1);
      }
      if (stop_.load()) return;
      seen = ticket_.load();
      if (id >= static_cast<int>(seen & 0xffff)) continue;  // not needed for this loop
      const std::function<void(int)>* job = job_;
      try {
        (*job)(id);
      } catch (...) {
        std::lock_guard<std::mutex> lk(m_);
        if (!error_) error_ = std::current_exception();
      }
      if (pending_.fetch_sub(1) == 1) {
        std::lock_guard<std::mutex> lk(m_);
        done_.notify_one();
      }
    }
  }

  std::atomic<bool> busy_{false};  // set by the caller of run()
  std::mutex m_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> workers_;
  // job_ is written by the caller before it publishes a ticket and read by the needed workers
  // after they see it (sequentially consistent atomics order them).
  const std::function<void(int)>* job_ = nullptr;
  std::exception_ptr error_;  // written under m_ by the workers, read by the caller when all are done
  std::atomic<std::uint64_t> ticket_{0};  // generation << 16 | number of tasks of the current loop
  std::atomic<int> pending_{0}, sleepers_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> spin_{true};  // poll before sleeping (no more threads than the hardware has)
  const pid_t owner_ = ::getpid();
};

/// job(k) for k in [0, t) on t threads (the pool's, or fresh ones when it is busy).
inline void run_partitions(int t, const std::function<void(int)>& job) {
  if (WorkerPool::instance().run(t, job)) return;
  std::vector<std::thread> pool;
  pool.reserve(t - 1);
  std::exception_ptr err;
  std::mutex err_m;
  for (int k = 1; k < t; ++k)
    pool.emplace_back([k, &job, &err, &err_m] {
      try {
        job(k);
      } catch (...) {
        std::lock_guard<std::mutex> lk(err_m);
        if (!err) err = std::current_exception();
      }
    });
  std::exception_ptr mine;
  try {
    job(0);
  } catch (...) {
    mine = std::current_exception();
  }
  for (auto& th : pool) th.join();
  if (mine) std::rethrow_exception(mine);
  if (err) std::rethrow_exception(err);
}

}  // namespace detail

template <class F>
void parallel_for(int threads, int n, const F& f) {
  if (threads <= 1 || n < 256) {
    for (int i = 0; i < n; ++i) f(i);
    return;
  }
  const int t = std::min(threads, n / 128 + 1);
  // Chunks of about n / 8t indices, taken by whichever thread is free: a thread that the host
  // deschedules (steal time on a VM) or that gets the costlier indices no longer holds up the
  // loop for its whole share. Which thread runs an index does not change what f(i) writes.
  const int chunk = std::max(64, n / (8 * t));
  std::atomic<int> next{0};
  detail::run_partitions(t, [n, chunk, &next, &f](int) {
    for (;;) {
      const int lo = next.fetch_add(chunk, std::memory_order_relaxed);
      if (lo >= n) return;
      const int hi = std::min(n, lo + chunk);
      for (int i = lo; i < hi; ++i) f(i);
    }
  });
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
    std::atomic<int> next{0};  // chunks taken by whichever thread is free (see parallel_for)
    detail::run_partitions(t, [chunks, &next, &run](int) {
      for (int c = next.fetch_add(1, std::memory_order_relaxed); c < chunks; c = next.fetch_add(1, std::memory_order_relaxed)) run(c);
    });
  }
  T total{};
  for (const T& s : part) total += s;
  return total;
}

/// Colour classes for Gauss-Seidel sweeps that run one class at a time in parallel: the items of
/// `order` (indices in [0, n)) are taken in that order, each gets the smallest colour no
/// already-coloured neighbour has; for_each_neighbour(i, visit) calls visit(j) for every item j
/// that i's update reads or writes. Returns the items per colour, each in `order`'s order (so the
/// sweep's result does not depend on the thread count).
template <class F>
std::vector<std::vector<int>> greedy_colour_classes(int n, const std::vector<int>& order, const F& for_each_neighbour) {
  std::vector<int> colour(static_cast<size_t>(n), -1);
  std::vector<std::vector<int>> classes;
  std::vector<char> used;
  for (int i : order) {
    used.assign(classes.size() + 1, 0);
    for_each_neighbour(i, [&](int j) {
      if (colour[j] >= 0) used[colour[j]] = 1;
    });
    int c = 0;
    while (used[c]) ++c;
    colour[i] = c;
    if (c == static_cast<int>(classes.size())) classes.emplace_back();
    classes[c].push_back(i);
  }
  return classes;
}

}  // namespace qc
