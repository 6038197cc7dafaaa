// The intrinsics command's file side: listing the images, reading --guess, and the result
// YAML. Kept apart from the CLI flow (intrinsics_command.cpp) and from the algorithms.
#include "stages/intrinsics/command_io.h"

#include <algorithm>
#include <cmath>
#include <regex>

#include "formats/session.h"
#include "formats/yaml_util.h"
#include "stages/common/stage.h"

namespace hm::intrinsics {

namespace fs = std::filesystem;

std::vector<fs::path> ListImages(const std::string& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  static const std::regex kExt(R"(\.(jpe?g|png|bmp|tiff?|pgm|ppm)$)", std::regex::icase);
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && std::regex_search(e.path().filename().string(), kExt)) {
      out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The guess: a calibration YAML (intrinsics, image) or a session.yaml (camera).
void ReadGuess(const std::string& path, formats::RingIntrinsics* k, formats::ImageGeometry* g) {
  const YAML::Node n = formats::LoadYamlFile(path);
  if (n["intrinsics"]) {
    *k = formats::IntrinsicsFromYaml(n["intrinsics"], path, "intrinsics");
    *g = formats::ImageGeometryFromYaml(n["image"], path, "image");
    return;
  }
  formats::Diagnostics diag;
  const formats::SessionMeta m = formats::SessionMetaFromYaml(n, path, &diag);
  if (!diag.ok()) {
    const auto& p = diag.problems().front();
    throw DataError(p.file + ":" + std::to_string(p.line) + ": " + p.message +
                    " (--guess: neither a calibration YAML nor a usable session.yaml)");
  }
  *k = m.camera.intrinsics;
  *g = m.camera.image;
}

YAML::Node ResultYaml(const IntrinsicsResult& r, const std::vector<BoardView>& views,
                      const BoardSpec& board, double square_mm, int rows, int cols,
                      const formats::ImageGeometry* guess_image,
                      const std::vector<std::pair<std::string, std::string>>& rejected_before) {
  std::vector<std::pair<std::string, std::string>> rejected = rejected_before;
  formats::Calibration cal;
  cal.intrinsics = r.intrinsics;
  if (guess_image) cal.image = *guess_image;
  cal.image.rows = rows;
  cal.image.cols = cols;
  if (!guess_image) {  // the radii the boards covered, where the model has data
    cal.image.ring_min_px = 1e9;
    for (size_t i = 0; i < views.size(); ++i) {
      for (const auto& uv : views[i].corners_uv) {
        const double rad = std::hypot(uv[0] - r.intrinsics.u0, uv[1] - r.intrinsics.v0);
        cal.image.ring_min_px = std::min(cal.image.ring_min_px, std::floor(rad));
        cal.image.ring_max_px = std::max(cal.image.ring_max_px, std::ceil(rad));
      }
    }
  }
  YAML::Node n = formats::CalibrationToYaml(cal);
  n.remove("camera_from_lidar");  // not estimated here
  n["rms_px"] = formats::YamlNum(r.rms_px);
  n["mean_error_px"] = formats::YamlNum(r.mean_error_px);
  n["max_error_px"] = formats::YamlNum(r.max_error_px);
  n["board"]["cols"] = board.cols;
  n["board"]["rows"] = board.rows;
  n["board"]["square_mm"] = formats::YamlNum(square_mm);
  n["per_image_rms_px"] = YAML::Node(YAML::NodeType::Map);
  n["used"] = YAML::Node(YAML::NodeType::Sequence);
  n["rejected"] = YAML::Node(YAML::NodeType::Sequence);
  for (const auto& v : r.views) {
    if (v.used) {
      n["per_image_rms_px"][v.name] = formats::YamlNum(v.rms_px);
      n["used"].push_back(v.name);
    } else {
      rejected.emplace_back(v.name, v.reason);
    }
  }
  for (const auto& [name, reason] : rejected) {
    YAML::Node e;
    e["image"] = name;
    e["reason"] = reason;
    n["rejected"].push_back(e);
  }
  return n;
}

}  // namespace hm::intrinsics
