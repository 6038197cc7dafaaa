#include "sim/rig.h"

#include <random>
#include <stdexcept>

#include "formats/yaml_util.h"
#include "sim/camera.h"
#include "sim/rng.h"
#include "stages/common/geometry.h"

namespace hm::sim {
namespace {

Eigen::Isometry3d Translation(const std::vector<double>& t) {
  if (t.size() != 3) throw std::invalid_argument("expected a 3-vector translation");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  return T;
}

// Uniform in ±[½, 1]·m: always a sizeable error, in either direction.
double Signed(std::mt19937_64& rng, double m) {
  std::uniform_real_distribution<double> u(0.5, 1.0);
  std::bernoulli_distribution s(0.5);
  return (s(rng) ? 1 : -1) * m * u(rng);
}

}  // namespace

Rig MakeRig(const SimOptions& o) {
  Rig r;
  r.base_from_yaw = Translation(o.gimbal.base_from_yaw_t_m);
  r.yaw_from_pitch = Translation(o.gimbal.yaw_from_pitch_t_m);
  r.pitch_from_lidar = Translation(o.gimbal.pitch_from_lidar_t_m);
  r.base_from_lidar0 = BaseFromLidar(r.base_from_yaw, r.yaw_from_pitch, r.pitch_from_lidar, 0, 0);
  r.lidar_from_imu = Translation(o.imu.lidar_from_imu_t_m);
  r.guess = NominalCalibration(o.camera);
  r.truth = r.guess;
  std::mt19937_64 rng = Stream(o.seed, "calibration");
  const double a = o.perturb.rot_deg, t = o.perturb.trans_m;
  const Eigen::Vector3d dr(Signed(rng, a), Signed(rng, a), Signed(rng, a));
  const Eigen::Vector3d dt(Signed(rng, t), Signed(rng, t), Signed(rng, t));
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
  delta.linear() = formats::RotationFromRxRyRz(dr.x() * kDeg, dr.y() * kDeg, dr.z() * kDeg);
  delta.translation() = dt;
  r.truth.camera_from_lidar = delta * r.guess.camera_from_lidar;
  r.truth.intrinsics.u0 += Signed(rng, o.perturb.centre_px);
  r.truth.intrinsics.v0 += Signed(rng, o.perturb.centre_px);
  std::uniform_real_distribution<double> u(-o.perturb.affine, o.perturb.affine);
  r.truth.intrinsics.c += u(rng);
  r.truth.intrinsics.d += u(rng);
  r.truth.intrinsics.e += u(rng);
  return r;
}

formats::SessionMeta MakeSessionMeta(const SimOptions& o, const Rig& rig,
                                     const std::vector<Eigen::Vector2d>& roi,
                                     const std::vector<Viewpoint>& stations) {
  formats::SessionMeta m;
  m.session_id = "sim-" + o.preset + "-" + std::to_string(o.seed);
  m.site = "simulated building (" + o.preset + ")";
  m.recorded_at = o.recorded_at;
  if (o.georeference.enabled) {
    m.georeference.present = true;
    m.georeference.lat_deg = o.georeference.lat_deg;
    m.georeference.lon_deg = o.georeference.lon_deg;
    m.georeference.h_m = o.georeference.h_m;
    m.georeference.heading_deg = o.georeference.heading_deg;
    m.georeference.crs = o.georeference.crs;
  }
  m.lidar.model = "livox-mid360";
  m.lidar.fov_horizontal_deg = 360;
  m.lidar.fov_vertical_min_deg = o.lidar.fov_min_deg;
  m.lidar.fov_vertical_max_deg = o.lidar.fov_max_deg;
  m.lidar.range_min_m = o.lidar.range_min_m;
  m.lidar.range_max_m = o.lidar.range_max_10_m;
  m.camera.model = "ring-omni";
  m.camera.image = rig.guess.image;
  m.camera.intrinsics = rig.guess.intrinsics;
  for (int i = 0; i < 3; ++i) {
    m.camera_from_lidar_rxyz[i] = o.camera.from_lidar_rxyz_deg[size_t(i)] * kDeg;
    m.camera_from_lidar_txyz[i] = o.camera.from_lidar_t_m[size_t(i)];
  }
  m.gimbal.base_from_yaw = rig.base_from_yaw;
  m.gimbal.yaw_from_pitch = rig.yaw_from_pitch;
  m.gimbal.pitch_from_lidar = rig.pitch_from_lidar;
  m.gimbal.encoder_sigma_deg = o.gimbal.encoder_sigma_deg;
  m.imu.acc_unit = "g";
  m.imu.lidar_from_imu = rig.lidar_from_imu;
  m.roi.present = true;
  m.roi.polygon = roi;
  m.roi.z_min = -0.1;
  m.roi.z_max = o.scene.height_m + 0.1;
  if (!stations.empty()) {
    m.calibration.present = true;
    m.calibration.station = stations[0].id;
    m.calibration.state = o.station.calibration_state;
  }
  return m;
}

YAML::Node MaterialsYaml(const Scene& scene) {
  YAML::Node mats(YAML::NodeType::Sequence);
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& mt = scene.materials[i];
    YAML::Node n;
    n["id"] = int(i);
    n["name"] = mt.name;
    n["albedo_rgb"] = std::vector<double>{mt.albedo.x(), mt.albedo.y(), mt.albedo.z()};
    n["albedo_rgb"].SetStyle(YAML::EmitterStyle::Flow);
    n["nir"] = mt.nir;
    n["retro"] = mt.retro;
    n["dropout"] = mt.dropout;
    mats.push_back(n);
  }
  return mats;
}

}  // namespace hm::sim
