#include "tests/fuzz/fuzz_util.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace hm::fuzz {
namespace fs = std::filesystem;

namespace {
void RemoveScratch() {
  std::error_code ec;
  fs::remove_all(ScratchDir(), ec);
}
}  // namespace

const std::string& ScratchDir() {
  // Never destroyed: RemoveScratch runs at exit, after the statics' destructors.
  static const std::string& dir = *new std::string([] {
    std::string base = "/dev/shm";
    if (!fs::is_directory(base)) base = std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp";
    const std::string d = base + "/hm-fuzz-" + std::to_string(::getpid());
    fs::create_directories(d);
    std::atexit(RemoveScratch);
    return d;
  }());
  return dir;
}

std::string WriteScratch(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = ScratchDir() + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("fuzz: cannot write " + path);
  if (size > 0 && std::fwrite(data, 1, size, f) != size) {
    std::fclose(f);
    throw std::runtime_error("fuzz: short write to " + path);
  }
  std::fclose(f);
  return path;
}

}  // namespace hm::fuzz
