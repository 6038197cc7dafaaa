// A raster of square cells over the map's xy plane, drawn into an SVG as one embedded PNG.
// Top views of a building's map have 10^4–10^5 occupied cells; one <rect> each made the demo
// report 9.6 MB, one pixel each is a few tens of kB.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace hm {

class CellRaster {
 public:
  // Cells of edge `cell` [m] with corners at origin + k · cell (origin 0: floor(x / cell)
  // indexing), covering [lo, hi]. Transparent until painted.
  CellRaster(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell,
             const Eigen::Vector2d& origin = Eigen::Vector2d::Zero());

  // Colours the cell holding (x, y) [m]; points outside the extent are ignored.
  void Paint(double x, double y, uint8_t r, uint8_t g, uint8_t b, uint8_t a = 255);

  // An SVG <image> of the raster for a drawing whose pixel of map point (x, y) is
  // ((x − x0) · scale, (y1 − y) · scale) [px], north up; `opacity` in [0, 1].
  std::string SvgImage(double x0, double y1, double scale, double opacity = 1.0) const;

  int cols() const { return cols_; }
  int rows() const { return rows_; }

 private:
  double cell_;
  Eigen::Vector2d origin_;
  long ix0_ = 0, iy1_ = 0;  // grid index of the first column, and one past the top row
  int cols_ = 0, rows_ = 0;
  std::vector<uint8_t> rgba_;
};

}  // namespace hm
