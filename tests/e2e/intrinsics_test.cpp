// `hybridmap intrinsics` as a binary: the real fisheye set (tests/data/fisheye2) calibrates to
// OCamCalib-class error, and each bad input exits 1 with a message naming the problem and
// leaves no output.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "formats/calibration.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {

namespace fs = std::filesystem;

std::string Fisheye2() { return test::SourceDir() + "/tests/data/fisheye2"; }

TEST(IntrinsicsCommand, Fisheye2CalibratesToOCamCalibClassError) {
  test::TempDir tmp("intrinsics");
  const std::string out = tmp / "fisheye2.yaml";
  const auto r = test::RunHybridmap("intrinsics --images '" + Fisheye2() +
                                    "' --board 6x8 --square-mm 117 --out '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("[15/15] Fisheye2_9.jpg"), std::string::npos) << r.output;
  const YAML::Node n = YAML::LoadFile(out);
  const auto k = formats::IntrinsicsFromYaml(n["intrinsics"], out, "intrinsics");
  const auto g = formats::ImageGeometryFromYaml(n["image"], out, "image");
  EXPECT_EQ(g.rows, 480);
  EXPECT_EQ(g.cols, 748);
  EXPECT_EQ(k.a.size(), 5u);
  // Measured: RMS 0.110 px over the 624 corners of 13 images, worst image 0.147 px
  // (docs/BENCHMARKS.md); the bounds leave ~35 % margin.
  EXPECT_LT(n["rms_px"].as<double>(), 0.15) << r.output;
  EXPECT_LE(n["mean_error_px"].as<double>(), n["rms_px"].as<double>());
  EXPECT_GE(n["used"].size(), 13u) << r.output;
  EXPECT_EQ(n["used"].size() + n["rejected"].size(), 15u);
  EXPECT_EQ(n["per_image_rms_px"].size(), n["used"].size());
  for (const auto& kv : n["per_image_rms_px"]) {
    EXPECT_LT(kv.second.as<double>(), 0.2) << kv.first.as<std::string>();
  }
  // The two images the set is known for: a board cut by the image circle, and one so oblique
  // that its far squares are a few pixels wide.
  ASSERT_EQ(n["rejected"].size(), 2u);
  EXPECT_EQ(n["rejected"][0]["image"].as<std::string>(), "Fisheye2_13.jpg");
  EXPECT_EQ(n["rejected"][1]["image"].as<std::string>(), "Fisheye2_5.jpg");
  EXPECT_NE(n["rejected"][1]["reason"].as<std::string>().find("outlier"), std::string::npos);
}

TEST(IntrinsicsCommand, EmptyFolderFails) {
  test::TempDir tmp("intrinsics");
  fs::create_directories(tmp / "empty");
  const auto r = test::RunHybridmap("intrinsics --images '" + tmp / "empty" +
                                    "' --board 6x8 --square-mm 117 --out '" + tmp / "o.yaml" + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no images"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "o.yaml"));
}

TEST(IntrinsicsCommand, WrongBoardSizeFindsNoBoard) {
  test::TempDir tmp("intrinsics");
  fs::create_directories(tmp / "two");
  for (const char* f : {"Fisheye2_1.jpg", "Fisheye2_2.jpg"}) {
    fs::copy_file(Fisheye2() + "/" + f, tmp / ("two/" + std::string(f)));
  }
  const auto r = test::RunHybridmap("intrinsics --images '" + tmp / "two" +
                                    "' --board 7x9 --square-mm 117 --out '" + tmp / "o.yaml" + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no board of 7x9 inner corners found in any of 2 image(s)"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(tmp / "o.yaml"));
}

TEST(IntrinsicsCommand, UnreadableImageIsNamed) {
  test::TempDir tmp("intrinsics");
  fs::create_directories(tmp / "bad");
  fs::copy_file(Fisheye2() + "/Fisheye2_1.jpg", tmp / "bad/a.jpg");
  test::WriteText(tmp / "bad/b.jpg", "not a JPEG\n");
  const auto r = test::RunHybridmap("intrinsics --images '" + tmp / "bad" +
                                    "' --board 6x8 --square-mm 117 --out '" + tmp / "o.yaml" + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("b.jpg: cannot read the image"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "o.yaml"));
}

// Four images (the minimum is min_views = 3) with a calibration YAML as the guess: its ring
// radii are kept; a guess that is neither format fails naming its file.
TEST(IntrinsicsCommand, GuessGivesTheCentreAndTheRing) {
  test::TempDir tmp("intrinsics");
  fs::create_directories(tmp / "four");
  for (const char* f : {"Fisheye2_1.jpg", "Fisheye2_2.jpg", "Fisheye2_3.jpg", "Fisheye2_4.jpg"}) {
    fs::copy_file(Fisheye2() + "/" + f, tmp / ("four/" + std::string(f)));
  }
  test::WriteText(tmp / "guess.yaml",
                  "intrinsics: {u0: 245, v0: 380, c: 1, d: 0, e: 0, a: [0, 200, 0, 0, 0]}\n"
                  "image: {rows: 480, cols: 748, ring_min_px: 0, ring_max_px: 260}\n");
  const std::string args = "intrinsics --images '" + tmp / "four" +
                           "' --board 6x8 --square-mm 117 --out '" + tmp / "o.yaml" + "'";
  auto r = test::RunHybridmap(args + " --guess '" + tmp / "guess.yaml" + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const YAML::Node n = YAML::LoadFile(tmp / "o.yaml");
  EXPECT_EQ(n["image"]["ring_max_px"].as<double>(), 260);
  EXPECT_EQ(n["used"].size(), 4u);
  EXPECT_LT(n["rms_px"].as<double>(), 0.15);
  EXPECT_FALSE(n["camera_from_lidar"]);  // not estimated here
  test::WriteText(tmp / "bad.yaml", "something: else\n");
  r = test::RunHybridmap(args + " --guess '" + tmp / "bad.yaml" + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("bad.yaml"), std::string::npos) << r.output;
}

TEST(IntrinsicsCommand, MalformedBoardIsAUsageError) {
  test::TempDir tmp("intrinsics");
  const auto r =
      test::RunHybridmap("intrinsics --images '" + Fisheye2() +
                         "' --board 6by8 --square-mm 117 --out '" + tmp / "o.yaml" + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--board '6by8'"), std::string::npos) << r.output;
}

TEST(IntrinsicsCommand, BadConfigValueIsAUsageErrorAndAFileIsNoFolder) {
  test::TempDir tmp("intrinsics");
  const std::string rest = "--board 6x8 --square-mm 117 --out '" + tmp / "o.yaml" + "'";
  auto r = test::RunHybridmap("intrinsics --images '" + Fisheye2() + "' " + rest +
                              " --set subpixel=bogus");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("intrinsics: config key 'subpixel'"), std::string::npos) << r.output;
  r = test::RunHybridmap("intrinsics --images '" + Fisheye2() + "/Fisheye2_1.jpg' " + rest);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("Fisheye2_1.jpg: not a folder"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp / "o.yaml"));
}

TEST(IntrinsicsCommand, HelpListsTheConfigKeys) {
  const auto r = test::RunHybridmap("intrinsics --help");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* s : {"--images", "--board", "--square-mm", "--guess", "subpixel",
                        "robust_scale_px", "(double, px)", "Exit codes"}) {
    EXPECT_NE(r.output.find(s), std::string::npos) << "help lacks '" << s << "'";
  }
}

}  // namespace
}  // namespace hm
