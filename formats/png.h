// PNG encoding (8-bit grey, RGB or RGBA; zlib deflate, no filter) and Base64, for pictures that
// stages embed in their SVGs as data: URIs. A writer only: images are read with OpenCV.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hm::formats {

// PNG bytes of a row-major image with `channels` ∈ {1, 3, 4} interleaved 8-bit samples.
// Throws std::invalid_argument on a size mismatch.
std::string EncodePng(int width, int height, int channels, const std::vector<uint8_t>& pixels);

// Standard Base64 (RFC 4648, with padding).
std::string Base64(const std::string& bytes);

}  // namespace hm::formats
