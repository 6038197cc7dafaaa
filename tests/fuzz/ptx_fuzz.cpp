// Leica PTX (tls/*.ptx): scan headers, matrices, point lines (formats/ptx.cpp; reads a path).
#include "formats/ptx.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = hm::fuzz::WriteScratch("in.ptx", data, size);
  hm::fuzz::ExpectFormatErrorsOnly([&] {
    const hm::formats::PtxData d = hm::formats::ReadPtx(path);
    d.cloud.CheckConsistent();
  });
  return 0;
}
