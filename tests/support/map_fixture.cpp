#include "tests/support/map_fixture.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <unordered_set>

#include "formats/pcd.h"
#include "formats/ply.h"
#include "formats/stations.h"

namespace hm::test {

size_t WriteStationMapFixture(const std::string& session_dir, const std::string& out_ply,
                              double voxel_m) {
  const std::string truth = session_dir + "/truth/stations.yaml";
  formats::PointCloud out;
  out.position_type = formats::ScalarType::kFloat64;
  std::unordered_set<long long> seen;
  for (const formats::StationPoses& st : formats::ReadStations(truth)) {
    for (const formats::StationStatePose& s : st.states) {
      const Eigen::Isometry3d& T = s.map_from_lidar;
      char name[32];
      std::snprintf(name, sizeof name, "state_%02d.pcd", s.state);
      const formats::PointCloud c =
          formats::ReadPcd(session_dir + "/stations/" + st.id + "/scans/" + name);
      for (const auto& p : c.xyz) {
        const Eigen::Vector3d q = T * p;
        if (voxel_m > 0) {
          // 21 bits per axis around the origin (±10 km at 1 cm).
          const Eigen::Vector3d g = (q / voxel_m).array().floor() + double(1 << 20);
          const long long key = (static_cast<long long>(g.x()) << 42) |
                                (static_cast<long long>(g.y()) << 21) |
                                static_cast<long long>(g.z());
          if (!seen.insert(key).second) continue;
        }
        out.xyz.push_back(q);
      }
    }
  }
  if (out.xyz.empty()) throw std::runtime_error(truth + ": no station scans found");
  formats::WritePly(out_ply, out);
  return out.xyz.size();
}

}  // namespace hm::test
