#include "core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <algorithm>
#include <sys/wait.h>
#include <unistd.h>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <random>
#include <vector>

namespace {

// parallel_sum: the same bits for any thread count (fixed chunks, chunk sums in order), and
// exactly the serial sum of the chunk sums; doubles of very different magnitudes make any other
// summation order visible.
TEST(Parallel, SumIsBitIdenticalForAnyThreadCount) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x(50000);
  for (size_t i = 0; i < x.size(); ++i) x[i] = std::ldexp(u(rng), static_cast<int>(i % 61) - 30);
  const int n = static_cast<int>(x.size()), chunk = 4096;
  double expected = 0;
  for (int c = 0; c * chunk < n; ++c) {
    double s = 0;
    for (int i = c * chunk; i < std::min(n, (c + 1) * chunk); ++i) s += x[i];
    expected += s;
  }
  for (int threads : {1, 2, 3, 8}) {
    const double got = qc::parallel_sum<double>(threads, n, [&](int i) { return x[i]; }, chunk);
    EXPECT_EQ(got, expected) << threads << " threads";
  }
  EXPECT_EQ(qc::parallel_sum<double>(4, 0, [&](int i) { return x[i]; }), 0.0);
}

TEST(Parallel, ForVisitsEveryIndexOnce) {
  std::vector<int> hits(10000, 0);
  qc::parallel_for(3, static_cast<int>(hits.size()), [&](int i) { ++hits[i]; });
  for (int h : hits) ASSERT_EQ(h, 1);
}

// The persistent workers: an exception thrown in any range reaches the caller (and the pool
// still works afterwards); a loop nested in a job and loops started by two application threads
// at once run to completion (the second caller runs its loop on fresh threads).
TEST(Parallel, ExceptionInAWorkerRangeReachesTheCaller) {
  for (int bad : {0, 9999}) {  // first range (calling thread), last range (a worker)
    EXPECT_THROW(qc::parallel_for(3, 10000, [&](int i) {
                   if (i == bad) throw std::runtime_error("boom");
                 }),
                 std::runtime_error);
  }
  std::vector<int> hits(5000, 0);
  qc::parallel_for(2, static_cast<int>(hits.size()), [&](int i) { ++hits[i]; });
  for (int h : hits) ASSERT_EQ(h, 1);
}

TEST(Parallel, NestedAndConcurrentLoopsComplete) {
  std::vector<std::atomic<int>> hits(300 * 400);
  qc::parallel_for(2, 300, [&](int i) {
    qc::parallel_for(2, 400, [&](int j) { ++hits[400 * i + j]; });
  });
  for (auto& h : hits) ASSERT_EQ(h.load(), 1);
  std::vector<double> sums(4, 0.0);
  std::vector<std::thread> callers;
  for (int c = 0; c < 4; ++c)
    callers.emplace_back([&, c] {
      for (int r = 0; r < 20; ++r) sums[c] = qc::parallel_sum<double>(2, 20000, [&](int i) { return double(i % 7); });
    });
  for (auto& t : callers) t.join();
  double expected = 0;
  for (int i = 0; i < 20000; ++i) expected += i % 7;
  for (double s : sums) EXPECT_EQ(s, expected);
}

// The workers poll for a short while before they sleep (WorkerPool::spin_until): loops back to
// back (polling path), loops after pauses longer than the poll (sleep and wake-up path), and
// loops of changing width, where some workers are not needed (the task count travels with the
// loop's ticket), must each run every index exactly once.
TEST(Parallel, LoopsOfChangingWidthWithAndWithoutPausesRunEveryIndexOnce) {
  std::vector<int> hits(4000);
  const int widths[] = {4, 2, 3, 4, 2, 2, 4, 3};
  for (int r = 0; r < 400; ++r) {
    const int t = widths[r % 8];
    const int n = 128 * (t - 1) + 1 + (r % 3) * 700;  // n / 128 + 1 caps the tasks at t or fewer
    std::fill(hits.begin(), hits.end(), 0);
    qc::parallel_for(t, n, [&](int i) { ++hits[i]; });
    for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i], 1) << "loop " << r << ", index " << i;
    if (r % 50 == 49) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// A child forked after the workers started has none of them: its loops must still run (on fresh
// threads), not wait for workers that exist only in the parent.
TEST(Parallel, LoopsRunInAChildForkedAfterTheWorkersStarted) {
  std::vector<int> warm(5000, 0);
  qc::parallel_for(2, static_cast<int>(warm.size()), [&](int i) { warm[i] = i; });  // workers exist now
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::alarm(20);  // a hang becomes SIGALRM, a failure below, not a stuck test
    std::vector<int> hits(5000, 0);
    qc::parallel_for(2, static_cast<int>(hits.size()), [&](int i) { ++hits[i]; });
    const double s = qc::parallel_sum<double>(2, 20000, [](int i) { return double(i % 3); });
    bool ok = s == 19999.0;
    for (int h : hits) ok = ok && h == 1;
    ::_exit(ok ? 0 : 1);
  }
  ASSERT_GT(pid, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "child killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(Parallel, GreedyColourClassesSeparateNeighboursAndKeepTheOrder) {
  // A 10 x 10 grid with diagonals (each cell's two triangles): every item in exactly one class,
  // no two neighbours in one class, each class in the given order, and the greedy bound holds
  // (a class index never exceeds the item's neighbour count).
  const int w = 10, n = w * w;
  auto neighbours = [w](int i, auto&& visit) {
    const int x = i % w, y = i / w;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || dx == -dy) continue;  // the 6 neighbours of a triangulated grid
        const int u = x + dx, v = y + dy;
        if (u >= 0 && u < w && v >= 0 && v < w) visit(v * w + u);
      }
  };
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = (i * 37) % n;  // a permutation (37 and 100 coprime)
  const auto classes = qc::greedy_colour_classes(n, order, neighbours);
  std::vector<int> colour(n, -1), position(n);
  for (int k = 0; k < n; ++k) position[order[k]] = k;
  int total = 0;
  for (size_t c = 0; c < classes.size(); ++c) {
    for (size_t k = 0; k < classes[c].size(); ++k) {
      const int i = classes[c][k];
      ASSERT_EQ(colour[i], -1);
      colour[i] = static_cast<int>(c);
      if (k > 0) EXPECT_LT(position[classes[c][k - 1]], position[i]);
      ++total;
    }
  }
  EXPECT_EQ(total, n);
  EXPECT_LE(classes.size(), 7u);
  for (int i = 0; i < n; ++i) {
    int degree = 0;
    neighbours(i, [&](int j) {
      EXPECT_NE(colour[i], colour[j]);
      ++degree;
    });
    EXPECT_LE(colour[i], degree);
  }
}

}  // namespace
