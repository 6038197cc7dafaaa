// Logging: every stage logs to stderr and to W/<stage>/log.txt with its name as prefix.
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>
#include <string>

namespace hm {

// A logger named after the stage; file_path empty means stderr only. `verbose` adds debug.
std::shared_ptr<spdlog::logger> MakeStageLogger(const std::string& stage,
                                                const std::string& file_path, bool verbose);

// Progress of long work, logged at most every `interval_s` seconds and at the end, as
// "<what>: 40% (400/1000)". Not thread-safe: tick it from the coordinating thread.
class Progress {
 public:
  Progress(spdlog::logger* log, std::string what, size_t total, double interval_s = 5.0);
  void Tick(size_t n = 1);
  void Done();

 private:
  spdlog::logger* log_;
  std::string what_;
  size_t total_, done_ = 0;
  double interval_s_;
  std::chrono::steady_clock::time_point start_, last_;
  bool finished_ = false;
};

}  // namespace hm
