// LAZ (export's map.laz read back, LAZ TLS references): the LASzip VLR, the chunk table and the
// layered POINT14 / RGB14 chunk decoder (formats/laz.cpp, laz_chunk_decode.cpp, laz_coder.cpp;
// reads a path). The seeds are small LAZ files of ours, PDRF 6 and 7, with several chunks.
#include "formats/laz.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = hm::fuzz::WriteScratch("in.laz", data, size);
  hm::fuzz::ExpectFormatErrorsOnly([&] {
    const hm::formats::LasData d = hm::formats::ReadLaz(path);
    d.cloud.CheckConsistent();
  });
  return 0;
}
