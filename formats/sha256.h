// SHA-256 (FIPS 180-4) for manifests: every stage records the hash of its inputs and outputs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace hm::formats {

class Sha256 {
 public:
  Sha256();
  void Update(const void* data, size_t size);
  // Returns the lowercase hex digest; the object must not be updated afterwards.
  std::string HexDigest();

 private:
  void Block(const uint8_t* p);
  uint32_t h_[8];
  uint8_t buf_[64];
  size_t buf_len_ = 0;
  uint64_t total_ = 0;
};

std::string Sha256Hex(const std::string& data);
// Streams the file; throws FormatError when it cannot be read.
std::string Sha256File(const std::string& path);

}  // namespace hm::formats
