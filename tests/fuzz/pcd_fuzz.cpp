// PCD (lidar/frames/*.pcd, stations/*/scans/*.pcd, tls/*.pcd): header, ascii, binary and LZF
// binary_compressed bodies (formats/pcd.cpp).
#include "formats/pcd.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  hm::fuzz::ExpectFormatErrorsOnly([&] {
    const hm::formats::PointCloud c = hm::formats::ParsePcd(bytes, "fuzz.pcd");
    c.CheckConsistent();  // a cloud handed back is whole: every field one value per point
  });
  return 0;
}
