#include "stages/common/options.h"

#include <gtest/gtest.h>

#include "formats/atomic_file.h"
#include "tests/support/test_support.h"

namespace hm {
namespace {

struct DemoOptions : StageOptions {
  double radius_m;
  int iterations;
  bool robust;
  std::string kernel;
  std::vector<double> bandwidths_px;
  void Bind(OptionBinder& b) override {
    b.Double("radius_m", &radius_m, "m", "Neighbourhood radius", 0.01, 10);
    b.Int("iterations", &iterations, "", "Iterations", 1, 100);
    b.Bool("robust", &robust, "Robust loss");
    b.String("kernel", &kernel, "Kernel", {"gaussian", "epanechnikov"});
    b.Doubles("bandwidths_px", &bandwidths_px, "px", "Bandwidths", 1, 8, 0.5, 64);
  }
  bool Check(std::string* why) const override {
    if (robust && iterations < 2) {
      *why = "robust needs iterations >= 2";
      return false;
    }
    return true;
  }
};

YAML::Node Section() {
  return YAML::Load(
      "{radius_m: 0.5, iterations: 10, robust: true, kernel: gaussian, "
      "bandwidths_px: [32, 16, 8]}");
}

std::string BindError(const std::string& yaml_overrides) {
  YAML::Node s = Section();
  YAML::Node o = YAML::Load(yaml_overrides);
  for (auto it = o.begin(); it != o.end(); ++it) s[it->first.Scalar()] = it->second;
  DemoOptions d;
  try {
    BindOptions("demo", s, &d);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Options, BindsEveryType) {
  DemoOptions d;
  std::string text = BindOptions("demo", Section(), &d);
  EXPECT_EQ(d.radius_m, 0.5);
  EXPECT_EQ(d.iterations, 10);
  EXPECT_TRUE(d.robust);
  EXPECT_EQ(d.kernel, "gaussian");
  EXPECT_EQ(d.bandwidths_px, (std::vector<double>{32, 16, 8}));
  EXPECT_NE(text.find("demo:"), std::string::npos);
  EXPECT_NE(text.find("radius_m: 0.5"), std::string::npos);
}

TEST(Options, ErrorsNameTheKey) {
  EXPECT_NE(BindError("{radius_m: 11}").find("'radius_m'"), std::string::npos);
  EXPECT_NE(BindError("{radius_m: 11}").find("out of range"), std::string::npos);
  EXPECT_NE(BindError("{iterations: 2.5}").find("'iterations'"), std::string::npos);
  EXPECT_NE(BindError("{robust: maybe}").find("'robust'"), std::string::npos);
  EXPECT_NE(BindError("{kernel: box}").find("one of gaussian|epanechnikov"), std::string::npos);
  EXPECT_NE(BindError("{bandwidths_px: [100]}").find("'bandwidths_px'"), std::string::npos);
  EXPECT_NE(BindError("{bandwidths_px: []}").find("'bandwidths_px'"), std::string::npos);
  EXPECT_NE(BindError("{typo_key: 1}").find("unknown config key(s) 'typo_key'"), std::string::npos);
  EXPECT_NE(BindError("{robust: true, iterations: 1}").find("robust needs"), std::string::npos);
  EXPECT_EQ(BindError("{}"), "");
}

TEST(Options, MissingKeyIsAnError) {
  YAML::Node s = Section();
  s.remove("kernel");
  DemoOptions d;
  EXPECT_THROW(BindOptions("demo", s, &d), ConfigError);
}

TEST(Options, OverrideOrderDefaultsThenFilesThenSets) {
  test::TempDir dir("opts");
  formats::WriteFileAtomic(dir / "a.yaml", "ingest:\n  max_imu_gap_s: 0.2\n  max_frame_gap_s: 2\n");
  formats::WriteFileAtomic(dir / "b.yaml", "ingest:\n  max_imu_gap_s: 0.3\n");
  YAML::Node d = ResolveSection("ingest", {}, {});
  EXPECT_EQ(d["max_imu_gap_s"].as<double>(), 0.05);  // configs/defaults.yaml
  YAML::Node r = ResolveSection("ingest", {dir / "a.yaml", dir / "b.yaml"},
                                {"ingest.max_frame_gap_s=3", "check_images=false"});
  EXPECT_EQ(r["max_imu_gap_s"].as<double>(), 0.3);  // the later file wins
  EXPECT_EQ(r["max_frame_gap_s"].as<double>(), 3);  // --set beats files
  EXPECT_EQ(r["check_images"].as<bool>(), false);
}

TEST(Options, ResolveRejectsUnknownKeysAndSections) {
  test::TempDir dir("opts2");
  formats::WriteFileAtomic(dir / "bad.yaml", "ingest:\n  max_imu_gapp_s: 0.2\n");
  formats::WriteFileAtomic(dir / "sect.yaml", "ingst:\n  max_imu_gap_s: 0.2\n");
  auto msg = [](auto f) {
    try {
      f();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg([&] { ResolveSection("ingest", {dir / "bad.yaml"}, {}); }).find("max_imu_gapp_s"),
            std::string::npos);
  EXPECT_NE(msg([&] {
              ResolveSection("ingest", {dir / "sect.yaml"}, {});
            }).find("unknown section 'ingst'"),
            std::string::npos);
  EXPECT_NE(msg([&] { ResolveSection("ingest", {}, {"nokey=1"}); }).find("'nokey'"),
            std::string::npos);
  EXPECT_NE(msg([&] { ResolveSection("ingest", {}, {"nosection.x=1"}); }).find("unknown section"),
            std::string::npos);
  EXPECT_NE(msg([&] { ResolveSection("ingest", {}, {"novalue"}); }).find("key=value"),
            std::string::npos);
}

TEST(Options, DefaultsFileIsFullyCommented) {
  // Every key in configs/defaults.yaml has a comment line right above it (docs with units).
  std::string text = test::ReadText(test::SourceDir() + "/configs/defaults.yaml");
  std::istringstream in(text);
  std::string line, prev;
  int keys = 0;
  while (std::getline(in, line)) {
    if (line.rfind("  ", 0) == 0 && line.find(':') != std::string::npos &&
        line.find('#') == std::string::npos && line[2] != ' ') {
      ++keys;
      EXPECT_NE(prev.find('#'), std::string::npos) << "undocumented key: " << line;
    }
    prev = line;
  }
  EXPECT_GT(keys, 5);
}

}  // namespace
}  // namespace hm
