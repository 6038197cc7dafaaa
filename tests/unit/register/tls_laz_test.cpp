// A TLS reference scan delivered as LAZ (LASzip-compressed LAS) reads like its LAS twin.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "formats/las.h"
#include "formats/laz.h"
#include "stages/register/tls_input.h"

namespace hm::reg {
namespace {

TEST(TlsLaz, LazScanReadsLikeItsLasTwin) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("hm_tls_laz_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  formats::PointCloud c;
  for (int i = 0; i < 3000; ++i) {
    c.xyz.emplace_back(0.01 * i, 2.0 + 0.001 * (i % 97), 1.5 - 0.002 * (i % 13));
  }
  formats::LasWriteOptions o;
  formats::WriteLas((dir / "s.las").string(), c, o);
  formats::WriteLaz((dir / "s.laz").string(), c, o, 1000);
  const auto las = ReadCloudPositions((dir / "s.las").string(), "las");
  const auto laz = ReadCloudPositions((dir / "s.laz").string(), "laz");
  ASSERT_EQ(laz.size(), c.size());
  EXPECT_EQ(laz, las);
  // Declared LAZ but plain LAS: the reader says so, naming the file.
  try {
    ReadCloudPositions((dir / "s.las").string(), "laz");
    ADD_FAILURE() << "LAS accepted as LAZ";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("s.las: not a LAZ file"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace hm::reg
