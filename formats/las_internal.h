// Byte-level helpers and sizes shared by the LAS writer (las.cpp) and reader
// (las_reader.cpp). Internal to formats/.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>

namespace hm::formats::internal {

constexpr uint16_t kLasHeaderSize14 = 375;  // R15 public header block of LAS 1.4
constexpr uint16_t kPdrf7Length = 36;       // bytes per PDRF 7 record
constexpr uint32_t kVlrHeaderSize = 54;
constexpr uint32_t kEvlrHeaderSize = 60;

// Appends a trivially copyable value in host order (little-endian on every supported host,
// which is LAS's byte order).
template <typename T>
void Put(std::string* out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out->append(b, sizeof(T));
}

// Appends s truncated or NUL-padded to exactly n bytes (LAS char[n] fields).
inline void PutFixed(std::string* out, const std::string& s, size_t n) {
  size_t k = std::min(s.size(), n);
  out->append(s.data(), k);
  out->append(n - k, '\0');
}

template <typename T>
T Get(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// A char[n] field up to its first NUL.
inline std::string GetFixed(const char* p, size_t n) {
  size_t k = 0;
  while (k < n && p[k] != '\0') ++k;
  return std::string(p, k);
}

}  // namespace hm::formats::internal
