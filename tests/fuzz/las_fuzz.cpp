// LAS 1.0-1.4 (tls/*.las): public header, VLRs/EVLRs, PDRF 0-3 and 6-8 records
// (formats/las_reader.cpp; reads a path).
#include "formats/las.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = hm::fuzz::WriteScratch("in.las", data, size);
  hm::fuzz::ExpectFormatErrorsOnly([&] {
    const hm::formats::LasData d = hm::formats::ReadLas(path);
    d.cloud.CheckConsistent();
  });
  return 0;
}
