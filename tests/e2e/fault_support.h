// Helpers of the fault-injection tests (crash_safety_test.cpp, robustness_test.cpp): a command
// running in the background, the processes it started, hashes of a work dir's outputs, and
// mounts (a small tmpfs, a read-only bind) that are undone when the test ends.
#pragma once

#include <sys/types.h>

#include <map>
#include <string>
#include <vector>

namespace hm::test {

// `sh -c command` in the background, stdout and stderr to `log_path`.
class Background {
 public:
  Background(const std::string& command, const std::string& log_path);
  ~Background();  // waits (a test never leaves a child behind)
  pid_t pid() const { return pid_; }
  bool Running();
  int Wait();  // exit code; -1 when killed by a signal
 private:
  pid_t pid_ = -1;
  bool done_ = false;
  int code_ = -1;
};

// Descendants of `root` whose argv[0] ends with `exe` and whose argv[1] is `arg1`.
std::vector<pid_t> FindDescendants(pid_t root, const std::string& exe, const std::string& arg1);

// relative path → SHA-256 of every regular file under dir, except the names in `skip`.
std::map<std::string, std::string> HashTree(const std::string& dir,
                                            const std::vector<std::string>& skip = {});
// Files under dir whose name holds ".tmp-" (AtomicFile's temporaries).
std::vector<std::string> TemporaryFiles(const std::string& dir);

// A mount made by the test (tmpfs of a size, or a read-only bind of a folder), unmounted on
// destruction. ok() is false (and why() says so) when mounting is not permitted here.
class Mount {
 public:
  static Mount Tmpfs(const std::string& at, long long size_bytes);
  static Mount ReadOnlyBind(const std::string& from, const std::string& at);
  Mount(Mount&& o) noexcept : at_(std::move(o.at_)), why_(std::move(o.why_)) { o.at_.clear(); }
  ~Mount();
  bool ok() const { return why_.empty(); }
  const std::string& why() const { return why_; }

 private:
  Mount() = default;
  std::string at_, why_;
};

// Sleeps in steps of `step_ms` until pred() or `max_s` seconds; returns pred().
template <typename Pred>
bool WaitFor(Pred pred, double max_s, int step_ms = 5);

}  // namespace hm::test

#include <chrono>
#include <thread>

template <typename Pred>
bool hm::test::WaitFor(Pred pred, double max_s, int step_ms) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(max_s);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(step_ms));
  }
  return true;
}
