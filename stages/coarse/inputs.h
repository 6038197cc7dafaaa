// The coarse stage's inputs (adapter side, with paths): W/ingest/'s index and canonical
// session.yaml, the IMU samples, the external trajectory, one LiDAR frame at a time.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "formats/session.h"
#include "formats/session_index.h"
#include "formats/tum.h"
#include "stages/coarse/coarse.h"
#include "stages/coarse/odometry.h"
#include "stages/common/stage.h"

namespace hm::coarse {

struct CoarseInputs {
  formats::SessionIndex index;
  Eigen::Isometry3d base_from_lidar = Eigen::Isometry3d::Identity();  // gimbal at 0, 0
  Eigen::Isometry3d lidar_from_imu = Eigen::Isometry3d::Identity();
  std::vector<formats::ImuSample> imu;         // mode lio: W/ingest/imu.csv [m/s², rad/s]
  std::vector<formats::StampedPose> external;  // mode external: external_trajectory
};

// Reads what mode `o.mode` needs, each file an input of the manifest.
CoarseInputs ReadCoarseInputs(const CoarseOptions& o, RunContext& ctx);
// One indexed frame's PCD with its per-point times (DataError without a field 't').
LidarFrame LoadFrame(const formats::IndexedFrame& f);

}  // namespace hm::coarse
