// Calibration YAML (--set calibrate.* files, truth/calibration.yaml, W/calibrate/): the YAML
// loader and the three sections (formats/calibration.cpp, formats/yaml_util.cpp).
#include "formats/calibration.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = hm::fuzz::WriteScratch("calibration.yaml", data, size);
  hm::fuzz::ExpectFormatErrorsOnly([&] { hm::formats::ReadCalibration(path); });
  return 0;
}
