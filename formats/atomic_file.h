// Atomic output: every file is written to a temporary sibling and renamed into place, so a
// crash or a failed stage never leaves a half-written file under its final name.
#pragma once

#include <fstream>
#include <string>

namespace hm::formats {

class AtomicFile {
 public:
  // Opens "<path>.tmp-<pid>-<n>" for binary writing; throws FormatError when it cannot.
  explicit AtomicFile(std::string path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  // Removes the temporary file unless Commit() succeeded.
  ~AtomicFile();

  std::ofstream& stream() { return out_; }
  const std::string& temp_path() const { return temp_; }
  // Flushes, checks the stream, fsyncs and renames onto the final path.
  void Commit();

 private:
  std::string path_;
  std::string temp_;
  std::ofstream out_;
  bool committed_ = false;
};

// Writes `content` to `path` atomically (creating parent directories).
void WriteFileAtomic(const std::string& path, const std::string& content);

// Removes the temporaries AtomicFile left under `dir` (recursively) when its process died before
// Commit or its destructor ran (SIGKILL, power loss): "<name>.tmp-<pid>-<n>" whose pid is no
// longer alive. Those of a live process are kept. Returns how many were removed.
int RemoveStaleTemporaries(const std::string& dir);

// Creates the directory and its parents; throws FormatError on failure.
void MakeDirs(const std::string& path);

// Reads a whole file; throws FormatError naming the file when it cannot.
std::string ReadFile(const std::string& path);

}  // namespace hm::formats
