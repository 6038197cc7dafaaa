#include "formats/png.h"

#include <zlib.h>

#include <stdexcept>

namespace hm::formats {
namespace {

void Put32(std::string* s, uint32_t v) {
  for (int k = 3; k >= 0; --k) s->push_back(char((v >> (8 * k)) & 0xff));
}

// One chunk: length, type, data, CRC-32 of type + data (PNG spec, section 5.3).
void Chunk(std::string* out, const char* type, const std::string& data) {
  Put32(out, uint32_t(data.size()));
  const std::string body = std::string(type, 4) + data;
  out->append(body);
  Put32(out, uint32_t(crc32(0L, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()))));
}

}  // namespace

std::string EncodePng(int width, int height, int channels, const std::vector<uint8_t>& pixels) {
  if (width <= 0 || height <= 0 || (channels != 1 && channels != 3 && channels != 4) ||
      pixels.size() != size_t(width) * size_t(height) * size_t(channels)) {
    throw std::invalid_argument("EncodePng: " + std::to_string(pixels.size()) + " bytes for a " +
                                std::to_string(width) + " x " + std::to_string(height) + " x " +
                                std::to_string(channels) + " image");
  }
  // Scanlines, each after its filter byte (0 = none).
  const size_t stride = size_t(width) * size_t(channels);
  std::string raw;
  raw.reserve((stride + 1) * size_t(height));
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);
    raw.append(reinterpret_cast<const char*>(pixels.data()) + size_t(y) * stride, stride);
  }
  uLongf n = compressBound(uLong(raw.size()));
  std::string z(n, '\0');
  if (compress2(reinterpret_cast<Bytef*>(z.data()), &n, reinterpret_cast<const Bytef*>(raw.data()),
                uLong(raw.size()), 9) != Z_OK) {
    throw std::runtime_error("EncodePng: zlib compression failed");
  }
  z.resize(n);
  std::string ihdr;
  Put32(&ihdr, uint32_t(width));
  Put32(&ihdr, uint32_t(height));
  const char colour = channels == 1 ? 0 : channels == 3 ? 2 : 6;  // grey, RGB, RGBA
  ihdr += std::string{char(8), colour, char(0), char(0),
                      char(0)};  // 8 bit, deflate, no filter, no interlace
  std::string out = "\x89PNG\r\n\x1a\n";
  Chunk(&out, "IHDR", ihdr);
  Chunk(&out, "IDAT", z);
  Chunk(&out, "IEND", "");
  return out;
}

std::string Base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = unsigned((unsigned char)in[i]) << 16 |
                       unsigned((unsigned char)in[i + 1]) << 8 | unsigned((unsigned char)in[i + 2]);
    out += k[v >> 18];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += k[v & 63];
  }
  if (i < in.size()) {
    unsigned v = unsigned((unsigned char)in[i]) << 16;
    if (i + 1 < in.size()) v |= unsigned((unsigned char)in[i + 1]) << 8;
    out += k[v >> 18];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace hm::formats
