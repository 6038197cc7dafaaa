// The simulated rig: the gimbal's fixed transforms, lidar_from_imu, the design calibration
// (what session.yaml states as the initial guess) and the true one (the guess perturbed per
// seed), and the session.yaml that describes it as a recorder would.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <vector>

#include "formats/calibration.h"
#include "formats/session.h"
#include "sim/scene.h"
#include "sim/sim_options.h"

namespace hm::sim {

struct Rig {
  Eigen::Isometry3d base_from_yaw, yaw_from_pitch, pitch_from_lidar;  // gimbal (FRAMES.md)
  Eigen::Isometry3d base_from_lidar0;  // pitch 0, yaw 0: the mobile-run mounting
  Eigen::Isometry3d lidar_from_imu;
  formats::Calibration guess;  // design values → session.yaml
  formats::Calibration truth;  // guess ⊕ perturbation (stream "calibration") → truth/
};

// Throws std::invalid_argument for malformed vectors in the options.
Rig MakeRig(const SimOptions& o);

// session.yaml: initial guesses, not the truth; ROI (map frame); calibration capture at the
// first station.
formats::SessionMeta MakeSessionMeta(const SimOptions& o, const Rig& rig,
                                     const std::vector<Eigen::Vector2d>& roi,
                                     const std::vector<Viewpoint>& stations);

// The material table (id = material_id of truth/scene.ply) for truth/sim.yaml.
YAML::Node MaterialsYaml(const Scene& scene);

}  // namespace hm::sim
