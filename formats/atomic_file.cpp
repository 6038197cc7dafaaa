#include "formats/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <vector>

#include "formats/error.h"

namespace hm::formats {
namespace fs = std::filesystem;

namespace {
std::atomic<int> g_temp_counter{0};

std::string ErrnoText() { return std::strerror(errno); }
}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  fs::path parent = fs::path(path_).parent_path();
  if (!parent.empty()) MakeDirs(parent.string());
  temp_ = path_ + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(g_temp_counter++);
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw FormatError(path_, 0, "cannot open temporary file for writing: " + ErrnoText());
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::Commit() {
  out_.flush();
  if (!out_) throw FormatError(path_, 0, "write failed: " + ErrnoText() + " (disk full?)");
  out_.close();
  // fsync so that the rename never exposes a file whose data is not on disk yet.
  int fd = ::open(temp_.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    throw FormatError(path_, 0, "cannot rename temporary file into place: " + ErrnoText());
  }
  committed_ = true;
}

void WriteFileAtomic(const std::string& path, const std::string& content) {
  AtomicFile f(path);
  f.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  f.Commit();
}

int RemoveStaleTemporaries(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  std::vector<fs::path> stale;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    // "<name>.tmp-<pid>-<n>": the pid is the last-but-one dash-separated part.
    const std::string name = it->path().filename().string();
    const size_t tmp = name.rfind(".tmp-");
    const size_t dash = name.rfind('-');
    if (tmp == std::string::npos || dash <= tmp + 5) continue;
    const std::string pid_text = name.substr(tmp + 5, dash - tmp - 5);
    const std::string n_text = name.substr(dash + 1);
    auto digits = [](const std::string& t) {
      return !t.empty() && t.size() < 10 && t.find_first_not_of("0123456789") == std::string::npos;
    };
    if (!digits(pid_text) || !digits(n_text)) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(pid_text));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    stale.push_back(it->path());
  }
  int removed = 0;
  for (const fs::path& p : stale) removed += fs::remove(p, ec) ? 1 : 0;
  return removed;
}

void MakeDirs(const std::string& path) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec) throw FormatError(path, 0, "cannot create directory: " + ec.message());
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw FormatError(path, 0, "cannot open file for reading");
  const std::streamoff size = in.tellg();
  if (size < 0) throw FormatError(path, 0, "cannot determine file size");
  std::string data(static_cast<size_t>(size), '\0');
  in.seekg(0);
  in.read(data.data(), size);
  if (in.gcount() != size) throw FormatError(path, 0, "read error");
  return data;
}

}  // namespace hm::formats
