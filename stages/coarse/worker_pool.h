// A parallel-for over persistent worker threads for the coarse stage's per-frame loops
// (undistortion, correspondence search): each of them is only ~1 ms of work, a few per frame.
// OpenMP's default barrier spins; on a shared, loaded machine a spinning thread waits for a
// preempted partner and burns the core it could have given away (measured on the demo: 2
// threads 170 s wall, 1 thread 41 s). Here the caller takes chunks too and, when none are
// left, waits only for helpers that hold a chunk, never for one that has not woken up yet;
// idle helpers sleep on a condition variable. Which thread computes an index never changes the
// result, so callers stay deterministic for any thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hm::coarse {

class WorkerPool {
 public:
  // threads: total threads including the caller's (1 = serial, no helper threads).
  explicit WorkerPool(int threads) {
    for (int i = 1; i < threads; ++i) helpers_.emplace_back([this] { Work(); });
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : helpers_) t.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Calls fn(begin, end) on chunks of [0, n) and returns when all of them are done.
  void For(size_t n, size_t chunk, const std::function<void(size_t, size_t)>& fn) {
    chunk = std::max<size_t>(1, chunk);
    if (helpers_.empty() || n <= chunk) {
      if (n > 0) fn(0, n);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(m_);
      fn_ = &fn;
      n_ = n;
      chunk_ = chunk;
      next_.store(0);
      ++generation_;
    }
    wake_.notify_all();
    RunChunks(fn, n, chunk);
    std::unique_lock<std::mutex> lock(m_);
    done_.wait(lock, [this] { return in_flight_ == 0; });
    fn_ = nullptr;  // helpers that wake up later find the job closed
  }

 private:
  void RunChunks(const std::function<void(size_t, size_t)>& fn, size_t n, size_t chunk) {
    for (size_t b = next_.fetch_add(chunk); b < n; b = next_.fetch_add(chunk)) {
      fn(b, std::min(n, b + chunk));
    }
  }

  void Work() {
    uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (!fn_) continue;
      const auto* fn = fn_;
      const size_t n = n_, chunk = chunk_;
      ++in_flight_;
      lock.unlock();
      RunChunks(*fn, n, chunk);
      lock.lock();
      if (--in_flight_ == 0) done_.notify_all();
    }
  }

  std::mutex m_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> helpers_;
  const std::function<void(size_t, size_t)>* fn_ = nullptr;  // the open job, under m_
  size_t n_ = 0, chunk_ = 1;
  std::atomic<size_t> next_{0};
  int in_flight_ = 0;  // helpers inside the open job, under m_
  uint64_t generation_ = 0;
  bool stop_ = false;
};

}  // namespace hm::coarse
