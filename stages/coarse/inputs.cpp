#include "stages/coarse/inputs.h"

#include "formats/pcd.h"
#include "formats/yaml_util.h"
#include "stages/common/geometry.h"

namespace hm::coarse {

CoarseInputs ReadCoarseInputs(const CoarseOptions& o, RunContext& ctx) {
  CoarseInputs in;
  const std::string index_path = ctx.WorkPath("ingest/index.json");
  in.index = formats::ReadSessionIndex(index_path);
  ctx.AddInput(index_path);
  if (in.index.frames.empty()) throw DataError(index_path + ": the session has no LiDAR frames");
  formats::Diagnostics diag;
  const std::string yaml_path = ctx.WorkPath("ingest/session.yaml");
  const formats::SessionMeta meta =
      formats::SessionMetaFromYaml(formats::LoadYamlFile(yaml_path), yaml_path, &diag);
  if (!diag.ok()) throw DataError(diag.problems().front().ToString());
  ctx.AddInput(yaml_path);
  in.base_from_lidar = BaseFromLidar(meta.gimbal.base_from_yaw, meta.gimbal.yaw_from_pitch,
                                     meta.gimbal.pitch_from_lidar, 0.0, 0.0);
  in.lidar_from_imu = meta.imu.lidar_from_imu;
  if (o.mode == "external") {
    in.external = formats::ReadTum(o.external_trajectory);
    if (in.external.size() < 2) {
      throw DataError(o.external_trajectory + ": needs at least 2 poses");
    }
    ctx.AddInput(o.external_trajectory);
  } else if (o.mode == "lio") {
    in.imu = formats::ReadImuCsv(in.index.imu_csv);
    ctx.AddInput(in.index.imu_csv);
  }
  return in;
}

LidarFrame LoadFrame(const formats::IndexedFrame& f) {
  const formats::PointCloud c = formats::ReadPcd(f.path);
  const formats::ScalarField* t = c.Find("t");
  if (!t) {
    throw DataError(f.path + ": no per-point time field 't' (needed for motion compensation)");
  }
  const formats::ScalarField* in = c.Find("intensity");
  LidarFrame lf;
  lf.stamp = f.stamp;
  lf.xyz = c.xyz;
  lf.t.resize(c.size());
  for (size_t i = 0; i < c.size(); ++i) lf.t[i] = static_cast<float>(t->values[i]);
  if (in) {
    lf.intensity.resize(c.size());
    for (size_t i = 0; i < c.size(); ++i) lf.intensity[i] = static_cast<float>(in->values[i]);
  }
  return lf;
}

}  // namespace hm::coarse
