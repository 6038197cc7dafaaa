#include "tests/e2e/fault_support.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "formats/sha256.h"
#include "tests/support/test_support.h"

namespace hm::test {
namespace fs = std::filesystem;

Background::Background(const std::string& command, const std::string& log_path) {
  pid_ = ::fork();
  if (pid_ == 0) {
    const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
}

Background::~Background() {
  if (pid_ > 0) Wait();
}

bool Background::Running() {
  if (done_ || pid_ <= 0) return false;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == 0) return true;
  done_ = true;
  code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return false;
}

int Background::Wait() {
  if (!done_ && pid_ > 0) {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    done_ = true;
    code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  return code_;
}

namespace {

// ppid of a live process, or -1.
pid_t ParentOf(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t close = s.rfind(')');  // the command name may hold spaces and parentheses
  if (close == std::string::npos) return -1;
  std::istringstream rest(s.substr(close + 2));
  char state;
  pid_t ppid = -1;
  rest >> state >> ppid;
  return ppid;
}

std::vector<std::string> Argv(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  std::vector<std::string> args;
  std::string a;
  while (std::getline(in, a, '\0')) args.push_back(a);
  return args;
}

}  // namespace

std::vector<pid_t> FindDescendants(pid_t root, const std::string& exe, const std::string& arg1) {
  std::vector<pid_t> found;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = std::stoi(name);
    bool below = false;
    for (pid_t p = ParentOf(pid); p > 1; p = ParentOf(p)) {
      if (p == root) {
        below = true;
        break;
      }
    }
    if (!below) continue;
    const auto args = Argv(pid);
    const auto ends_with = [](const std::string& s, const std::string& t) {
      return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
    };
    if (args.size() >= 2 && ends_with(args[0], exe) && args[1] == arg1) found.push_back(pid);
  }
  return found;
}

std::map<std::string, std::string> HashTree(const std::string& dir,
                                            const std::vector<std::string>& skip) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (std::find(skip.begin(), skip.end(), name) != skip.end()) continue;
    out[fs::relative(e.path(), dir).string()] = formats::Sha256File(e.path().string());
  }
  return out;
}

std::vector<std::string> TemporaryFiles(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) {
      out.push_back(e.path().string());
    }
  }
  return out;
}

Mount Mount::Tmpfs(const std::string& at, long long size_bytes) {
  Mount m;
  fs::create_directories(at);
  const auto r = RunCommand("mount -t tmpfs -o size=" + std::to_string(size_bytes) +
                            " hm-test-tmpfs '" + at + "'");
  if (r.exit_code != 0)
    m.why_ = "cannot mount a tmpfs (needs root): " + r.output;
  else
    m.at_ = at;
  return m;
}

Mount Mount::ReadOnlyBind(const std::string& from, const std::string& at) {
  Mount m;
  fs::create_directories(at);
  auto r = RunCommand("mount --bind '" + from + "' '" + at + "'");
  if (r.exit_code != 0) {
    m.why_ = "cannot bind-mount (needs root): " + r.output;
    return m;
  }
  m.at_ = at;
  r = RunCommand("mount -o remount,bind,ro '" + at + "'");
  if (r.exit_code != 0) m.why_ = "cannot remount read-only: " + r.output;
  return m;
}

Mount::~Mount() {
  if (!at_.empty()) RunCommand("umount '" + at_ + "'");
}

}  // namespace hm::test
