// TUM trajectories (truth/trajectory.tum, W/coarse/trajectory.tum): formats/tum.cpp.
#include "formats/tum.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  hm::fuzz::ExpectFormatErrorsOnly([&] { hm::formats::ParseTum(text, "fuzz.tum"); });
  return 0;
}
