// PNG and JPEG headers (camera/*, stations/*/images/*: ingest reads every image's size and
// depth from its header, formats/image_header.cpp; reads a path).
#include "formats/image_header.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = hm::fuzz::WriteScratch("in.img", data, size);
  hm::fuzz::ExpectFormatErrorsOnly([&] { hm::formats::ReadImageInfo(path); });
  return 0;
}
