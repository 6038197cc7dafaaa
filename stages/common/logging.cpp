#include "stages/common/logging.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>

namespace hm {

std::shared_ptr<spdlog::logger> MakeStageLogger(const std::string& stage,
                                                const std::string& file_path, bool verbose) {
  std::vector<spdlog::sink_ptr> sinks;
  sinks.push_back(std::make_shared<spdlog::sinks::stderr_sink_mt>());
  if (!file_path.empty()) {
    sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(file_path, true));
  }
  auto log = std::make_shared<spdlog::logger>(stage, sinks.begin(), sinks.end());
  log->set_pattern("%Y-%m-%dT%H:%M:%S.%e [%n] %l: %v");
  log->set_level(verbose ? spdlog::level::debug : spdlog::level::info);
  log->flush_on(spdlog::level::info);
  return log;
}

Progress::Progress(spdlog::logger* log, std::string what, size_t total, double interval_s)
    : log_(log), what_(std::move(what)), total_(total), interval_s_(interval_s) {
  start_ = last_ = std::chrono::steady_clock::now();
}

void Progress::Tick(size_t n) {
  done_ += n;
  auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_).count() >= interval_s_ && done_ < total_) {
    last_ = now;
    log_->info("{}: {:.0f}% ({}/{})", what_,
               total_ ? 100.0 * double(done_) / double(total_) : 100.0, done_, total_);
  }
  if (done_ >= total_) Done();
}

void Progress::Done() {
  if (finished_) return;
  finished_ = true;
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  log_->info("{}: done ({} in {:.1f} s)", what_, done_, s);
}

}  // namespace hm
