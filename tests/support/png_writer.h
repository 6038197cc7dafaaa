// A minimal PNG writer for fixtures (8-bit grayscale, uncompressed deflate blocks), so the
// test support library needs no image library.
#pragma once

#include <cstdint>
#include <string>

namespace hm::test {

// Writes a rows×cols 8-bit grayscale PNG filled with a horizontal ramp around `level`.
void WriteGrayPng(const std::string& path, int rows, int cols, uint8_t level);

}  // namespace hm::test
