#include "formats/image_header.h"

#include <fstream>
#include <vector>

#include "formats/error.h"

namespace hm::formats {
namespace {
uint32_t Be32(const uint8_t* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | p[3];
}
uint16_t Be16(const uint8_t* p) { return uint16_t((p[0] << 8) | p[1]); }
}  // namespace

ImageInfo ReadImageInfo(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, 0, "cannot open image");
  std::vector<uint8_t> head(64 * 1024);
  in.read(reinterpret_cast<char*>(head.data()), std::streamsize(head.size()));
  head.resize(size_t(in.gcount()));
  ImageInfo info;
  static const uint8_t kPng[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  if (head.size() >= 8 && std::equal(kPng, kPng + 8, head.begin())) {
    if (head.size() < 33 || std::string(head.begin() + 12, head.begin() + 16) != "IHDR") {
      throw FormatError(path, 0, "truncated PNG header");
    }
    info.kind = "png";
    info.cols = int(Be32(&head[16]));
    info.rows = int(Be32(&head[20]));
    info.bit_depth = head[24];
    switch (head[25]) {
      case 0:
        info.channels = 1;
        break;
      case 2:
        info.channels = 3;
        break;
      case 3:
        info.channels = 3;
        break;  // palette
      case 4:
        info.channels = 2;
        break;
      case 6:
        info.channels = 4;
        break;
      default:
        throw FormatError(path, 0, "unknown PNG colour type");
    }
    return info;
  }
  if (head.size() >= 3 && head[0] == 0xff && head[1] == 0xd8) {
    info.kind = "jpeg";
    size_t i = 2;
    while (i + 4 <= head.size()) {
      if (head[i] != 0xff) throw FormatError(path, 0, "corrupt JPEG marker stream");
      uint8_t marker = head[i + 1];
      if (marker == 0xff) {
        ++i;
        continue;
      }
      uint16_t len = Be16(&head[i + 2]);
      bool sof =
          (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc);
      if (sof) {
        if (i + 10 > head.size()) break;
        info.bit_depth = head[i + 4];
        info.rows = Be16(&head[i + 5]);
        info.cols = Be16(&head[i + 7]);
        info.channels = head[i + 9];
        return info;
      }
      i += 2 + len;
    }
    throw FormatError(path, 0, "JPEG without a frame header in its first 64 KiB");
  }
  throw FormatError(path, 0, "not a PNG or JPEG file");
}

}  // namespace hm::formats
