// Colourization of a LiDAR map from ring-camera images through the calibration (the paper's
// eq. 1: p_camera = camera_from_lidar · lidar_from_map · p_map, then Π of eq. 2–5). Pure
// algorithm: no files, no config parsing.
//
// Per image (a "view"): every map point within range is projected; a z-buffer of splatted
// LiDAR points (each point covers a disc of `point_radius_m` on the surface, so near occluders
// cover many pixels) gives the nearest depth per cell, and a point whose range exceeds that
// depth plus a tolerance is hidden in this view: it never takes the foreground's colour. The
// tolerance is what a surface inclined up to max_incidence_deg spans in range over the point's
// footprint and one z-buffer cell; steeper surfaces may be judged hidden (they are resolved
// poorly anyway), occluders nearer than the tolerance in front of a surface are not seen.
// Only points with enough neighbours in the map occlude: a lone LiDAR mixed-pixel return,
// floating between a foreground edge and the background, would otherwise hide the background
// from every other viewpoint. Visible points whose capture time lies in the view's time window
// get a colour sample with a weight = local resolution of the ring at the point's θ [px/rad] ×
// cos(incidence on the surface, from the point's PCA normal) / range [m], i.e. image pixels
// per metre of surface: views where the ring resolves the point best win. Each point keeps
// its `blend_views` best samples and takes the weighted mean of those that agree with the best
// one (within 40 DN per channel: the others show an edge or a silhouette, not noise, and would
// blur the texture). A point no view sees is flagged uncoloured.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "formats/calibration.h"
#include "stages/export/colorize_blocks.h"
#include "stages/export/surfaces.h"

namespace hm::exporter {

// 8-bit RGB image, row-major, interleaved (u = row, v = column as in the camera model).
struct RgbImage {
  int rows = 0, cols = 0;
  std::vector<uint8_t> rgb;  // rows * cols * 3
};

struct ColorizeOptions {
  double min_range_m;          // closer points are neither coloured nor occluders (rig) [m]
  double max_range_m;          // farther points are not coloured by a view [m]
  double zbuffer_cell_px;      // z-buffer cell edge [px]
  double point_radius_m;       // surface radius one map point stands for in the z-buffer at
                               // most; denser maps: twice the local spacing [m]
  int max_splat_cells;         // largest splat radius [cells] (bounds the cost of near points)
  double depth_tolerance_m;    // a point up to this much behind the nearest depth is visible [m]
  double max_incidence_deg;    // steepest surface (angle to the view ray) the test allows [deg]
  int blend_views;             // best samples averaged per point (1 = take the best view) [-]
  double ring_margin_px;       // samples this close to the ring mask's edges are refused [px]
  int min_occluder_neighbors;  // fewer map points (itself included, at most 12 counted) within
                               // 6 point radii: the point (a mixed return) occludes nothing [-]
  double blend_gate_dn;        // samples farther than this from the best-resolved one in some
                               // channel are left out of the blend [8-bit DN]
};

// One image's pose and the capture-time window of the points it may colour.
struct ColorView {
  Eigen::Isometry3d camera_from_map = Eigen::Isometry3d::Identity();
  double t_min = 0, t_max = 0;  // session clock [s]; points with time in [t_min, t_max]
};

struct ColorizeResult {
  std::vector<uint8_t> rgb;      // 3 per point; uncoloured points hold 0, see `colored`
  std::vector<uint8_t> colored;  // 1 when the point got a colour
  std::vector<uint8_t> views;    // samples used per point (<= blend_views)
  size_t colored_count = 0;
  size_t hidden_samples = 0;   // (point, view) pairs refused by the depth test
  size_t visible_samples = 0;  // (point, view) pairs that gave a colour sample
  int views_used = 0;          // views that coloured at least one point
  size_t isolated_points = 0;  // points with too few neighbours to occlude (mixed returns)
};

// Checks the options; returns false with the reason.
bool CheckColorizeOptions(const ColorizeOptions& o, std::string* why);

// Accumulates views one at a time (so that only one image is in memory), then Finish().
// `points` (map frame [m]) and `time` (capture times [s]) must outlive the object.
class Colorizer {
 public:
  // Throws std::invalid_argument for bad options or a time count that differs from points.
  Colorizer(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& time,
            const formats::Calibration& cal, const ColorizeOptions& o);
  // Depth test and colour samples of one view; the image must have the calibration's size.
  // Returns the number of points the view gave a sample to.
  size_t AddView(const ColorView& view, const RgbImage& image);
  // False when no point's time falls in the view's window: AddView would sample nothing, so the
  // view (and the loading of its images) can be skipped with the same result. Exact up to the
  // bins of a time histogram, i.e. it may say true for a view that then samples nothing.
  bool HasPointsInWindow(const ColorView& view) const;
  // Weighted mean of each point's best samples that agree with its best one.
  ColorizeResult Finish() const;

 private:
  const std::vector<Eigen::Vector3d>& points_;
  const std::vector<double>& time_;
  formats::Calibration cal_;
  ColorizeOptions o_;
  long grid_rows_ = 0, grid_cols_ = 0;
  // Every per-point array below is in the blocks' order (blocks_.order maps back).
  PointBlocks blocks_;
  std::unique_ptr<ThetaMask> theta_mask_;
  std::vector<float> best_w_, best_rgb_;  // blend_views samples per point, best first
  std::vector<float> zbuf_;
  std::vector<std::vector<float>> zbufs_;  // one per thread, merged into zbuf_
  std::vector<float> radius_;              // each point's z-buffer disc radius [m]
  std::vector<Eigen::Vector3f> normal_;    // PCA normal, zero where there is no plane
  std::vector<uint8_t> occluder_;          // 1: enough neighbours to occlude
  // Point times as a histogram: bin b holds the points with time in t0 + [b, b+1) · bin_s_;
  // time_cum_[b] counts the points of the bins before b.
  double time_t0_ = 0, time_bin_s_ = 1;
  std::vector<size_t> time_cum_;
  bool any_time_ = false;  // a point's time is not finite: every window holds it
  size_t isolated_ = 0;    // points too isolated to occlude (min_occluder_neighbors)
  size_t hidden_ = 0, visible_ = 0;
  int views_used_ = 0;
};

// Pixels per radian of view direction at polar angle θ: the smaller of the radial (r'(θ)) and
// the tangential (r(θ)/sin θ) resolution of the ring model.
double RingResolution(const formats::RingIntrinsics& k, double theta);

}  // namespace hm::exporter
