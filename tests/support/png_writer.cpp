#include "tests/support/png_writer.h"

#include <filesystem>
#include <fstream>
#include <vector>

namespace hm::test {
namespace {

uint32_t Crc32(const uint8_t* p, size_t n, uint32_t crc = 0xffffffffu) {
  for (size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return crc;
}

void Be32(std::vector<uint8_t>* v, uint32_t x) {
  for (int s = 24; s >= 0; s -= 8) v->push_back(uint8_t(x >> s));
}

void Chunk(std::vector<uint8_t>* out, const char* type, const std::vector<uint8_t>& data) {
  Be32(out, uint32_t(data.size()));
  std::vector<uint8_t> td(type, type + 4);
  td.insert(td.end(), data.begin(), data.end());
  out->insert(out->end(), td.begin(), td.end());
  Be32(out, Crc32(td.data(), td.size()) ^ 0xffffffffu);
}

}  // namespace

void WriteGrayPng(const std::string& path, int rows, int cols, uint8_t level) {
  std::vector<uint8_t> raw;
  for (int r = 0; r < rows; ++r) {
    raw.push_back(0);  // filter type none
    for (int c = 0; c < cols; ++c) raw.push_back(uint8_t(level + (c * 32) / cols));
  }
  // zlib stream of stored (uncompressed) deflate blocks of at most 65535 bytes.
  std::vector<uint8_t> z = {0x78, 0x01};
  uint32_t a = 1, b = 0;
  for (uint8_t x : raw) {
    a = (a + x) % 65521;
    b = (b + a) % 65521;
  }
  for (size_t off = 0; off < raw.size() || off == 0; off += 65535) {
    size_t len = std::min<size_t>(65535, raw.size() - off);
    z.push_back(off + len >= raw.size() ? 1 : 0);
    z.push_back(uint8_t(len & 0xff));
    z.push_back(uint8_t(len >> 8));
    z.push_back(uint8_t(~len & 0xff));
    z.push_back(uint8_t((~len >> 8) & 0xff));
    z.insert(z.end(), raw.begin() + long(off), raw.begin() + long(off + len));
    if (raw.empty()) break;
  }
  Be32(&z, (b << 16) | a);
  std::vector<uint8_t> out = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  std::vector<uint8_t> ihdr;
  Be32(&ihdr, uint32_t(cols));
  Be32(&ihdr, uint32_t(rows));
  ihdr.insert(ihdr.end(), {8, 0, 0, 0, 0});  // 8-bit, grayscale, deflate, filter 0, no interlace
  Chunk(&out, "IHDR", ihdr);
  Chunk(&out, "IDAT", z);
  Chunk(&out, "IEND", {});
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(out.data()), std::streamsize(out.size()));
}

}  // namespace hm::test
