#include "sim/stations.h"

#include <cmath>
#include <stdexcept>

#include "formats/error.h"
#include "formats/yaml_util.h"

namespace hm::sim {

std::vector<Eigen::Vector2d> RoiPolygon(const Scene& s) {
  const Room& r = s.rooms.at(0);
  double y0 = r.y0, y1 = r.y1;
  if (s.corridor_x1 > s.corridor_x0) {
    y0 = std::min(y0, s.corridor_y0);
    y1 = std::max(y1, s.corridor_y1);
  }
  return {{r.x0, y0}, {r.x1, y0}, {r.x1, y1}, {r.x0, y1}};
}

double Clearance(const RayCaster& caster, const Eigen::Vector3d& base) {
  double best = 1e9;
  const Eigen::Vector3d o = base + Eigen::Vector3d(0, 0, 0.3);
  for (int i = 0; i < 16; ++i) {
    const double a = 2 * M_PI * i / 16;
    Hit h;
    if (!caster.Cast(o, Eigen::Vector3d(std::cos(a), std::sin(a), 0), &h)) return 0;
    best = std::min(best, h.range);
  }
  return best;
}

std::vector<Viewpoint> AutoViewpoints(const Scene& s, const RayCaster& caster, int count) {
  const Room& r = s.rooms.at(0);
  const double xm = 0.5 * (r.x0 + r.x1), ym = 0.5 * (r.y0 + r.y1);
  const double qy = 0.25 * (r.y1 - r.y0), qx = 0.25 * (r.x1 - r.x0);
  // Candidates in order of usefulness: both halves of the room (either side of its central
  // column), the corridor in front of the door, then the room's sides.
  std::vector<Eigen::Vector2d> cand = {{xm, ym - qy}, {xm, ym + qy}};
  if (s.corridor_x1 > s.corridor_x0)
    cand.emplace_back(r.door_x, 0.5 * (s.corridor_y0 + s.corridor_y1));
  cand.emplace_back(xm - qx, ym);
  cand.emplace_back(xm + qx, ym);
  std::vector<Viewpoint> out;
  for (const auto& c : cand) {
    if (int(out.size()) == count) break;
    if (Clearance(caster, Eigen::Vector3d(c.x(), c.y(), 0)) < 0.6) continue;
    Viewpoint v;
    char id[16];
    std::snprintf(id, sizeof id, "S%02d", int(out.size()) + 1);
    v.id = id;
    v.x = c.x();
    v.y = c.y();
    v.yaw_deg = 30.0 * double(out.size());  // vary heading so stations see the rig differently
    out.push_back(v);
  }
  if (int(out.size()) < count) {
    throw std::invalid_argument(
        "stations: the ROI has room for only " + std::to_string(out.size()) +
        " auto-placed stations (station.count = " + std::to_string(count) + ")");
  }
  return out;
}

std::vector<Viewpoint> ReadViewpoints(const std::string& path) {
  const YAML::Node root = formats::LoadYamlFile(path);
  const YAML::Node list = root["viewpoints"];
  if (!list.IsSequence() || list.size() == 0) {
    throw formats::FormatError(path, formats::YamlLine(root),
                               "viewpoints: expected a non-empty list");
  }
  std::vector<Viewpoint> out;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node e = list[i];
    const std::string key = "viewpoints[" + std::to_string(i) + "]";
    Viewpoint v;
    char id[16];
    std::snprintf(id, sizeof id, "S%02d", int(i) + 1);
    v.id = e["id"] ? formats::YamlString(e["id"], path, key + ".id") : std::string(id);
    v.x = formats::YamlDouble(e["x"], path, key + ".x");
    v.y = formats::YamlDouble(e["y"], path, key + ".y");
    v.z = e["z"] ? formats::YamlDouble(e["z"], path, key + ".z") : 0.0;
    v.yaw_deg = formats::YamlDouble(e["yaw_deg"], path, key + ".yaw_deg");
    for (const auto& w : out) {
      if (w.id == v.id)
        throw formats::FormatError(path, formats::YamlLine(e),
                                   key + ".id: duplicate '" + v.id + "'");
    }
    out.push_back(v);
  }
  return out;
}

Eigen::Isometry3d PoseOf(const Viewpoint& v) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::AngleAxisd(v.yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(v.x, v.y, v.z);
  return T;
}

}  // namespace hm::sim
