// PLY (tls/*.ply, scene meshes): header, ascii and both binary bodies, faces (formats/ply.cpp).
#include "formats/ply.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  hm::fuzz::ExpectFormatErrorsOnly([&] {
    const hm::formats::PlyData d = hm::formats::ParsePly(bytes, "fuzz.ply");
    d.cloud.CheckConsistent();
  });
  return 0;
}
