// What makes a view of the colourization cheap (colorize.h): the map cut into small spatial
// blocks, each a bounding sphere and a capture-time range, so that a view skips whole blocks
// out of its range, out of its ring's polar band or out of its time window without touching
// their points; and per point, its offset from its block's centre (12 bytes instead of 24, read
// once per pass). Pure algorithm: no files, no options.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "formats/calibration.h"

namespace hm::exporter {

struct PointBlocks {
  struct Block {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // map frame [m]
    double radius = 0;            // every point of the block lies within this of the centre [m]
    uint32_t begin = 0, end = 0;  // its points: [begin, end) in block order
    double t_min = 0, t_max = 0;  // range of the finite capture times of its points [s]
    bool all_times_finite = true;
  };
  std::vector<Block> blocks;
  std::vector<uint32_t> order;          // block order → the caller's point index
  std::vector<Eigen::Vector3f> offset;  // block order: point − its block's centre [m]
};

// Blocks of cubes `edge_m` wide (wider when the map spans more than 2^20 of them per axis).
// Points with a non-finite coordinate are in no block (a view never sees them). Throws
// std::invalid_argument past 2^32 − 1 points.
PointBlocks MakeBlocks(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& time,
                       double edge_m);

// Which polar angles θ (camera frame, from +z) a ring camera can map into its image, and into
// its ring band (ρ about (u0, v0) within [ring_lo, ring_hi]), in bins of π/kBins, found by
// sampling θ and the azimuth densely; a query widens its interval by two bins, so the answer
// errs only towards "maybe".
class ThetaMask {
 public:
  ThetaMask(const formats::ImageGeometry& g, const formats::RingIntrinsics& k, double ring_lo,
            double ring_hi);
  // Whether some θ in [lo, hi] [rad] may project into the image / into the ring band.
  bool MayBeInImage(double lo, double hi) const { return Any(in_image_, lo, hi); }
  bool MayBeInRing(double lo, double hi) const { return Any(in_ring_, lo, hi); }

 private:
  static constexpr int kBins = 1024;
  bool Any(const std::vector<int>& cum, double lo, double hi) const;
  std::vector<int> in_image_, in_ring_;  // cumulative counts of the marked bins, kBins + 1
};

}  // namespace hm::exporter
