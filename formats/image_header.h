// Reads the size and channel count of a PNG or JPEG from its header, without decoding it,
// so that ingest can check thousands of images quickly.
#pragma once

#include <string>

namespace hm::formats {

struct ImageInfo {
  std::string kind;  // "png" or "jpeg"
  int rows = 0, cols = 0, channels = 0, bit_depth = 0;
};

// Throws FormatError naming the file when it is neither PNG nor JPEG or the header is cut.
ImageInfo ReadImageInfo(const std::string& path);

}  // namespace hm::formats
