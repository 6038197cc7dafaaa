// E57 (tls/*.e57): header, pages, XML, data3D prototypes, binary sections and packets
// (formats/e57_reader.cpp, e57_pages.cpp, e57_xml.cpp; reads a path). Every whole 1024-byte
// page of the input gets its CRC-32C recomputed before the read: a mutated page would
// otherwise stop at the checksum, and the bytes would never reach the XML and packet parsers.
// (The CRC check itself is tested in tests/unit/formats/e57_test.cpp.)
#include <string>

#include "formats/e57.h"
#include "formats/e57_internal.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace e57 = hm::formats::e57;
  std::string b(reinterpret_cast<const char*>(data), size);
  for (size_t page = 0; (page + 1) * e57::kPageSize <= b.size(); ++page) {
    auto* p = reinterpret_cast<uint8_t*>(&b[page * e57::kPageSize]);
    const uint32_t crc = e57::Crc32c(p, e57::kPageData);
    for (int i = 0; i < 4; ++i) p[e57::kPageData + i] = uint8_t(crc >> (8 * (3 - i)));
  }
  const std::string path =
      hm::fuzz::WriteScratch("in.e57", reinterpret_cast<const uint8_t*>(b.data()), b.size());
  hm::fuzz::ExpectFormatErrorsOnly([&] {
    hm::formats::ReadE57Info(path);
    const hm::formats::E57Data d = hm::formats::ReadE57(path);
    d.cloud.CheckConsistent();
  });
  return 0;
}
