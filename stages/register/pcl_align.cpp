// The PCL-backed part of register: FPFH + RANSAC global alignment.
#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <utility>

#include "stages/register/register.h"

namespace hm::reg {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Eigen::Vector3d Centroid(const Points& p) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& x : p) c += x;
  return p.empty() ? c : Eigen::Vector3d(c / double(p.size()));
}

// PCL works in float: clouds are moved to their centroid first (survey coordinates can be
// kilometres away, where float steps are millimetres).
Cloud::Ptr ToPcl(const Points& p, const Eigen::Vector3d& origin) {
  Cloud::Ptr c(new Cloud);
  c->reserve(p.size());
  for (const auto& x : p) {
    const Eigen::Vector3f q = (x - origin).cast<float>();
    c->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  return c;
}

Eigen::Isometry3d Translation(const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = t;
  return T;
}

// A float 4x4 from PCL to a rigid transform, re-orthonormalized in double.
Eigen::Isometry3d FromPcl(const Eigen::Matrix4f& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Matrix3d R = m.block<3, 3>(0, 0).cast<double>();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  T.linear() = svd.matrixU() * svd.matrixV().transpose();
  T.translation() = m.block<3, 1>(0, 3).cast<double>();
  return T;
}

pcl::PointCloud<pcl::FPFHSignature33>::Ptr Features(const Cloud::Ptr& c, const RegisterOptions& o) {
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(o.num_threads);
  ne.setInputCloud(c);
  ne.setSearchMethod(tree);
  ne.setRadiusSearch(o.fpfh_normal_radius_m);
  ne.compute(*normals);
  pcl::PointCloud<pcl::FPFHSignature33>::Ptr f(new pcl::PointCloud<pcl::FPFHSignature33>);
  pcl::FPFHEstimationOMP<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fe(o.num_threads);
  fe.setInputCloud(c);
  fe.setInputNormals(normals);
  fe.setSearchMethod(tree);
  fe.setRadiusSearch(o.fpfh_feature_radius_m);
  fe.compute(*f);
  return f;
}

bool HasDescriptor(const pcl::FPFHSignature33& f) { return std::isfinite(f.histogram[0]); }

// Index of each query's nearest descriptor in `cloud` (−1 without a descriptor).
std::vector<int> NearestDescriptors(const pcl::PointCloud<pcl::FPFHSignature33>::Ptr& cloud,
                                    const pcl::PointCloud<pcl::FPFHSignature33>& queries) {
  pcl::PointCloud<pcl::FPFHSignature33>::Ptr valid(new pcl::PointCloud<pcl::FPFHSignature33>);
  std::vector<int> back;
  for (size_t i = 0; i < cloud->size(); ++i) {
    if (!HasDescriptor((*cloud)[i])) continue;
    valid->push_back((*cloud)[i]);
    back.push_back(static_cast<int>(i));
  }
  std::vector<int> out(queries.size(), -1);
  if (valid->empty()) return out;
  pcl::KdTreeFLANN<pcl::FPFHSignature33> tree;
  tree.setInputCloud(valid);
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  for (size_t i = 0; i < queries.size(); ++i) {
    if (!HasDescriptor(queries[i])) continue;
    if (tree.nearestKSearch(queries[i], 1, idx, d2) == 1) out[i] = back[size_t(idx[0])];
  }
  return out;
}

// Both global searches start here: the clouds voxel-downsampled, moved to their centroids for
// PCL's float, and their FPFH descriptors.
struct Prepared {
  Points target, source;   // downsampled, in the caller's frame
  Eigen::Vector3d ct, cs;  // centroids
  Cloud::Ptr tc, sc;       // the downsampled clouds about their centroids
  pcl::PointCloud<pcl::FPFHSignature33>::Ptr tf, sf;
};
Prepared Prepare(const Points& target, const Points& source, const RegisterOptions& o) {
  Prepared p;
  p.target = Downsample(target, o.global_voxel_size_m);
  p.source = Downsample(source, o.global_voxel_size_m);
  p.ct = Centroid(p.target);
  p.cs = Centroid(p.source);
  p.tc = ToPcl(p.target, p.ct);
  p.sc = ToPcl(p.source, p.cs);
  p.tf = Features(p.tc, o);
  p.sf = Features(p.sc, o);
  return p;
}

}  // namespace

FeatureMatches FpfhMatches(const Points& target, const Points& source, const RegisterOptions& o) {
  Prepared p = Prepare(target, source, o);
  const std::vector<int> s_to_t = NearestDescriptors(p.tf, *p.sf);
  FeatureMatches m;
  for (size_t i = 0; i < s_to_t.size(); ++i) {
    if (s_to_t[i] >= 0) m.matches.push_back({static_cast<int>(i), s_to_t[i]});
  }
  m.target = std::move(p.target);
  m.source = std::move(p.source);
  return m;
}

GlobalResult GlobalAlign(const Points& target, const Points& source, const RegisterOptions& o) {
  const Prepared p = Prepare(target, source, o);
  const Cloud::Ptr &tc = p.tc, &sc = p.sc;
  const auto &tf = p.tf, &sf = p.sf;
  const Eigen::Vector3d &ct = p.ct, &cs = p.cs;
  pcl::SampleConsensusPrerejective<pcl::PointXYZ, pcl::PointXYZ, pcl::FPFHSignature33> ransac;
  ransac.setInputSource(sc);
  ransac.setSourceFeatures(sf);
  ransac.setInputTarget(tc);
  ransac.setTargetFeatures(tf);
  ransac.setMaximumIterations(o.ransac_iterations);
  ransac.setNumberOfSamples(3);
  ransac.setCorrespondenceRandomness(5);
  ransac.setSimilarityThreshold(0.9f);
  ransac.setMaxCorrespondenceDistance(o.ransac_inlier_distance_m);
  ransac.setInlierFraction(float(o.ransac_min_inlier_fraction));
  Cloud aligned;
  ransac.align(aligned);
  GlobalResult r;
  r.converged = ransac.hasConverged();
  r.inliers = int(ransac.getInliers().size());
  r.fitness = ransac.getFitnessScore(o.ransac_inlier_distance_m);
  r.target_from_source =
      Translation(ct) * FromPcl(ransac.getFinalTransformation()) * Translation(-cs);
  return r;
}

}  // namespace hm::reg
