// The parallel loop of the GICP core (covariances and linearization): chunks handed out from an
// atomic counter to a few std::threads, whose waits block instead of spinning.
//
// Why not an OpenMP loop: libgomp's threads spin-wait (OMP_WAIT_POLICY active by default) at
// every barrier and between regions. A registration has ~10 short regions; on a machine whose
// cores are shared with other jobs, the thread that finishes first burns its time slice
// spinning while its partner waits to be scheduled, so 2 threads took 3x the CPU time of 1 and
// ran slower (docs/BENCHMARKS.md, "GICP"). Here a finished thread simply exits and the caller
// sleeps in join(). Thread start-up costs ~20-50 us per loop, small against loops of >= 1 ms.
#pragma once

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace hm::gicp_internal {

// Calls body(chunk, worker) once for every chunk in [0, num_chunks), on up to num_threads
// threads; `worker` in [0, num_threads) names the calling thread, for per-thread scratch.
// Which thread runs which chunk varies, so bodies must write only per-chunk results. Inside
// an enclosing OpenMP region (a caller parallel over pairs) it runs serially, as a nested
// OpenMP loop would. The first exception a body throws is rethrown here after all threads end.
template <typename Body>
void ParallelChunks(int num_threads, int num_chunks, const Body& body) {
  const int threads = std::max(1, std::min(num_threads, num_chunks));
  if (threads == 1 || omp_in_parallel()) {
    for (int c = 0; c < num_chunks; ++c) body(c, 0);
    return;
  }
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](int worker) {
    try {
      for (int c = next.fetch_add(1, std::memory_order_relaxed);
           c < num_chunks && !failed.load(std::memory_order_relaxed);
           c = next.fetch_add(1, std::memory_order_relaxed)) {
        body(c, worker);
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<size_t>(threads - 1));
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace hm::gicp_internal
