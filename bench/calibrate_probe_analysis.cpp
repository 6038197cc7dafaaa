#include "bench/calibrate_probe_analysis.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <string>

#include "formats/calibration.h"
#include "formats/pcd.h"
#include "formats/session.h"
#include "formats/session_index.h"
#include "formats/stations.h"
#include "formats/yaml_util.h"
#include "sim/camera.h"
#include "sim/config.h"
#include "sim/ray_caster.h"
#include "sim/session_sim.h"
#include "stages/calibrate/calibrate.h"
#include "stages/calibrate/core.h"
#include "stages/calibrate/outputs.h"
#include "stages/calibrate/solver.h"
#include "stages/common/camera_model.h"
#include "stages/common/geometry.h"
#include "stages/common/options.h"

namespace hm::calibrate::probe {

// Image gradient of the blurred grey fused image (what the sub-pixel step uses).

Gradient MakeGradient(const Image8& fused, double blur) {
  cv::Mat img(fused.rows, fused.cols, CV_8UC(fused.channels),
              const_cast<uint8_t*>(fused.data.data())),
      grey;
  if (fused.channels == 3) {
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = img.clone();
  }
  grey.convertTo(grey, CV_32F);
  if (blur > 0) cv::GaussianBlur(grey, grey, cv::Size(0, 0), blur);
  Gradient g;
  cv::Sobel(grey, g.gu, CV_32F, 0, 1, 3);
  cv::Sobel(grey, g.gv, CV_32F, 1, 0, 3);
  return g;
}

// δ = (ω: rotation vector on the left of R [rad], t [m], u0, v0 [px]) applied to `c`.
formats::Calibration Apply(const formats::Calibration& c, const Eigen::Matrix<double, 8, 1>& d) {
  formats::Calibration x = c;
  x.camera_from_lidar.linear() = ExpSO3(d.head<3>()) * c.camera_from_lidar.linear();
  x.camera_from_lidar.translation() += d.segment<3>(3);
  x.intrinsics.u0 += d[6];
  x.intrinsics.v0 += d[7];
  return x;
}

bool Proj(const formats::Calibration& c, const Eigen::Vector3d& p, Eigen::Vector2d* uv) {
  return RingCamera(c.intrinsics).Project(c.camera_from_lidar * p, uv) &&
         InRing(c.image, c.intrinsics, *uv);
}

// 3-D edge tangents of P by PCA of the neighbours within `radius` (zero when not line-like).
std::vector<Eigen::Vector3d> Tangents(const std::vector<Eigen::Vector3d>& P, double radius) {
  std::vector<Eigen::Vector3d> t(P.size(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < P.size(); ++i) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::vector<size_t> nb;
    for (size_t j = 0; j < P.size(); ++j)
      if ((P[j] - P[i]).squaredNorm() < radius * radius) nb.push_back(j);
    if (nb.size() < 4) continue;
    for (size_t j : nb) mean += P[j];
    mean /= double(nb.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (size_t j : nb) C += (P[j] - mean) * (P[j] - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    if (es.eigenvalues()[2] > 10 * es.eigenvalues()[1]) t[i] = es.eigenvectors().col(2);
  }
  return t;
}

// Signed offsets at `cal` and the point-to-edge (normal distance) IRLS optimum from it.
void Analyze(const std::string& name, const EdgeSet& q, const Gradient& grad,
             const std::vector<Eigen::Vector3d>& P, const formats::Calibration& truth,
             bool orient_pairs) {
  const EdgeDistance dist = BuildEdgeDistance(q);
  int used = 0;
  const double pe = ProjectionError(dist, P, truth, 0.1, &used);
  // Offsets at the truth.
  const Eigen::Vector2d c0(truth.intrinsics.u0, truth.intrinsics.v0);
  double sum_e = 0, n_e = 0;
  double sec[8][2][3] = {};  // sector, orientation (0: normal radial, 1: tangential), (sum, n, |.|)
  auto nearest = [&](const Eigen::Vector2d& uv) -> int {
    const int u = int(std::lround(uv.x())), v = int(std::lround(uv.y()));
    if (u < 0 || v < 0 || u >= dist.rows || v >= dist.cols) return -1;
    return dist.nearest[size_t(u) * dist.cols + v];
  };
  for (const auto& p : P) {
    Eigen::Vector2d uv;
    if (!Proj(truth, p, &uv)) continue;
    const int k = nearest(uv);
    if (k < 0) continue;
    const Eigen::Vector2d o = uv - dist.q[size_t(k)];
    if (o.norm() > 2.0) continue;
    Eigen::Vector2d n = grad.At(dist.q[size_t(k)]);
    if (n.norm() < 1e-6) continue;
    n.normalize();
    const double e = n.dot(o);  // > 0: the point lies on the bright side of the edge
    sum_e += e;
    n_e += 1;
    const Eigen::Vector2d rad = (uv - c0).normalized();
    const Eigen::Vector2d tan(-rad.y(), rad.x());
    const double phi = std::atan2(rad.y(), rad.x());
    const int s = std::clamp(int((phi + M_PI) / (2 * M_PI) * 8), 0, 7);
    const int orient = std::abs(n.dot(rad)) > std::abs(n.dot(tan)) ? 0 : 1;
    // Offset along the normal, expressed along the fixed direction (radial or tangential) so
    // that the sign no longer depends on which side is bright.
    const Eigen::Vector2d axis = orient == 0 ? rad : tan;
    sec[s][orient][0] += e * n.dot(axis) / std::abs(n.dot(axis)) * 1.0;
    sec[s][orient][1] += 1;
  }
  std::printf(
      "\n== %s: projection error at truth %.3f px (%d points), mean signed offset "
      "toward bright %.3f px (%g pairs)\n",
      name.c_str(), pe, used, sum_e / std::max(1.0, n_e), n_e);
  std::printf("   sector (phi deg):      ");
  for (int s = 0; s < 8; ++s) std::printf("%7.0f", -180 + 45 * (s + 0.5));
  std::printf("\n   radial-normal mean:    ");
  for (int s = 0; s < 8; ++s) std::printf("%7.3f", sec[s][0][0] / std::max(1.0, sec[s][0][1]));
  std::printf("\n   tangential-normal mean:");
  for (int s = 0; s < 8; ++s) std::printf("%7.3f", sec[s][1][0] / std::max(1.0, sec[s][1][1]));
  std::printf("\n");
  // IRLS on the normal distances (Huber 0.5 px), re-associating every iteration.
  Eigen::Matrix<double, 8, 1> d = Eigen::Matrix<double, 8, 1>::Zero();
  const std::vector<Eigen::Vector3d> tang =
      orient_pairs ? Tangents(P, 0.08) : std::vector<Eigen::Vector3d>();
  int rejected = 0;
  for (int it = 0; it < 15; ++it) {
    rejected = 0;
    const formats::Calibration cur = Apply(truth, d);
    Eigen::Matrix<double, 8, 8> H = Eigen::Matrix<double, 8, 8>::Zero();
    Eigen::Matrix<double, 8, 1> b = Eigen::Matrix<double, 8, 1>::Zero();
    for (const auto& p : P) {
      Eigen::Vector2d uv;
      if (!Proj(cur, p, &uv)) continue;
      const int k = nearest(uv);
      if (k < 0) continue;
      const Eigen::Vector2d qk = dist.q[size_t(k)];
      if ((uv - qk).norm() > 2.0) continue;
      Eigen::Vector2d n = grad.At(qk);
      if (n.norm() < 1e-6) continue;
      n.normalize();
      if (orient_pairs) {
        const size_t ip = size_t(&p - P.data());
        if (tang[ip].isZero()) {
          ++rejected;
          continue;
        }
        Eigen::Vector2d u2;
        RingCamera(cur.intrinsics).Project(cur.camera_from_lidar * (p + 0.02 * tang[ip]), &u2);
        const Eigen::Vector2d dirp = (u2 - uv).normalized();
        if (std::abs(dirp.dot(n)) > std::sin(30 * kDeg)) {
          ++rejected;
          continue;
        }
      }
      const double e = n.dot(uv - qk);
      Eigen::Matrix<double, 1, 8> J;
      for (int j = 0; j < 8; ++j) {
        Eigen::Matrix<double, 8, 1> h = d;
        const double eps = j < 3 ? 1e-6 : (j < 6 ? 1e-5 : 1e-3);
        h[j] += eps;
        Eigen::Vector2d up;
        RingCamera(Apply(truth, h).intrinsics).Project(Apply(truth, h).camera_from_lidar * p, &up);
        J[j] = n.dot(up - uv) / eps;
      }
      const double w = std::abs(e) < 0.5 ? 1.0 : 0.5 / std::abs(e);
      H += w * J.transpose() * J;
      b += w * J.transpose() * e;
    }
    H.diagonal() += 1e-9 * H.diagonal().maxCoeff() * Eigen::Matrix<double, 8, 1>::Ones();
    d -= H.ldlt().solve(b);
  }
  {
    // The stage's KDE solve started at the truth (last bandwidth only, everything free).
    SolveOptions so;
    const double h = std::getenv("PROBE_H") ? std::atof(std::getenv("PROBE_H")) : 1.0;
    so.bandwidths_px = {h};
    so.kernel = "gaussian";
    so.step_per_bandwidth = 0.25;
    so.robust_loss = std::getenv("PROBE_LOSS") ? std::getenv("PROBE_LOSS") : "cauchy";
    so.robust_scale =
        std::getenv("PROBE_LOSS_SCALE") ? std::atof(std::getenv("PROBE_LOSS_SCALE")) : 1.0;
    so.max_iterations = 50;
    so.poly_degree = 4;
    so.intrinsics_from_round = 0;
    so.bound_centre_px = 5;
    so.bound_a = {20, 10, 5, 2.5, 1.25};
    so.bound_affine = 0.01;
    so.bound_translation_m = 0.05;
    so.bound_rotation_deg = 8;
    so.trim_fraction = 0.1;
    formats::Calibration start = truth;
    start.intrinsics.a.resize(5, 0.0);
    const SolveResult r = Solve(q, P, start, so);
    const double rot = RotationAngle(CanonicalGauge(r.calibration).camera_from_lidar,
                                     CanonicalGauge(truth).camera_from_lidar) /
                       kDeg;
    std::printf(
        "   KDE optimum (h=%.2g px) from the truth: rot %.3f deg, t %.4f m, intrinsics %.2f px\n",
        h, rot, TranslationDistance(r.calibration.camera_from_lidar, truth.camera_from_lidar),
        IntrinsicsDifferencePx(truth, r.calibration.intrinsics, 1));
  }
  if (orient_pairs)
    std::printf("   orientation: %d pairs rejected in the last iteration\n", rejected);
  std::printf(
      "   point-to-edge optimum from the truth: rot %.3f deg [%.3f %.3f %.3f], t %.4f m "
      "[%.4f %.4f %.4f], centre [%.2f %.2f] px\n",
      d.head<3>().norm() / kDeg, d[0] / kDeg, d[1] / kDeg, d[2] / kDeg, d.segment<3>(3).norm(),
      d[3], d[4], d[5], d[6], d[7]);
}

}  // namespace hm::calibrate::probe
