// The fine stage's output maps from the registered scans: the fine map (the ROI) and the
// merged map (coarse outside the ROI, fine inside). Pure: clouds in, clouds out.
#include "stages/common/geometry.h"
#include "stages/fine/fine.h"

namespace hm::fine {

formats::PointCloud FineMap(const std::vector<formats::PointCloud>& raw_scans,
                            const std::vector<Eigen::Isometry3d>& map_from_lidar,
                            const formats::Roi& roi, double roi_margin_m) {
  formats::PointCloud fine;
  formats::ScalarField fid{"scan_id", formats::ScalarType::kInt32, {}};
  formats::ScalarField fin{"intensity", formats::ScalarType::kFloat32, {}};
  for (size_t k = 0; k < raw_scans.size(); ++k) {
    const formats::PointCloud& raw = raw_scans[k];
    const formats::ScalarField* in = raw.Find("intensity");
    for (size_t i = 0; i < raw.size(); ++i) {
      const Eigen::Vector3d p = map_from_lidar[k] * raw.xyz[i];
      if (!InRoi(roi, p, roi_margin_m)) continue;
      fine.xyz.push_back(p);
      fid.values.push_back(static_cast<double>(k));
      fin.values.push_back(in ? in->values[i] : 0.0);
    }
  }
  fine.fields = {std::move(fid), std::move(fin)};
  return fine;
}

formats::PointCloud MergedMap(const formats::PointCloud& coarse, const formats::PointCloud& fine,
                              const formats::Roi& roi, double roi_margin_m) {
  formats::PointCloud merged;
  formats::ScalarField min{"intensity", formats::ScalarType::kFloat32, {}};
  formats::ScalarField msrc{"source", formats::ScalarType::kUInt8, {}};  // 0 coarse, 1 fine
  const formats::ScalarField* cin = coarse.Find("intensity");
  for (size_t i = 0; i < coarse.size(); ++i) {
    if (roi.present && InRoi(roi, coarse.xyz[i], roi_margin_m)) continue;
    merged.xyz.push_back(coarse.xyz[i]);
    min.values.push_back(cin ? cin->values[i] : 0.0);
    msrc.values.push_back(0);
  }
  const formats::ScalarField* fin = fine.Find("intensity");
  for (size_t i = 0; i < fine.size(); ++i) {
    merged.xyz.push_back(fine.xyz[i]);
    min.values.push_back(fin ? fin->values[i] : 0.0);
    msrc.values.push_back(1);
  }
  merged.fields = {std::move(min), std::move(msrc)};
  return merged;
}

}  // namespace hm::fine
