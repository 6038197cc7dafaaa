#include "stages/common/cell_raster.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "formats/png.h"

namespace hm {

CellRaster::CellRaster(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell,
                       const Eigen::Vector2d& origin)
    : cell_(cell), origin_(origin) {
  if (!(cell > 0)) throw std::invalid_argument("CellRaster: cell must be > 0");
  ix0_ = long(std::floor((lo.x() - origin.x()) / cell));
  const long iy0 = long(std::floor((lo.y() - origin.y()) / cell));
  cols_ = int(std::max(1L, long(std::floor((hi.x() - origin.x()) / cell)) - ix0_ + 1));
  iy1_ = std::max(iy0 + 1, long(std::floor((hi.y() - origin.y()) / cell)) + 1);
  rows_ = int(iy1_ - iy0);
  if (double(cols_) * rows_ > 1e8) throw std::invalid_argument("CellRaster: too many cells");
  rgba_.assign(size_t(cols_) * size_t(rows_) * 4, 0);
}

void CellRaster::Paint(double x, double y, uint8_t r, uint8_t g, uint8_t b, uint8_t a) {
  const long c = long(std::floor((x - origin_.x()) / cell_)) - ix0_;
  const long row = iy1_ - 1 - long(std::floor((y - origin_.y()) / cell_));  // row 0: north
  if (c < 0 || row < 0 || c >= cols_ || row >= rows_) return;
  uint8_t* p = &rgba_[(size_t(row) * size_t(cols_) + size_t(c)) * 4];
  p[0] = r, p[1] = g, p[2] = b, p[3] = a;
}

std::string CellRaster::SvgImage(double x0, double y1, double scale, double opacity) const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  // Nearest-neighbour scaling keeps cells square and sharp, as the <rect>s were.
  s << "<image x=\"" << (origin_.x() + double(ix0_) * cell_ - x0) * scale << "\" y=\""
    << (y1 - origin_.y() - double(iy1_) * cell_) * scale << "\" width=\"" << cols_ * cell_ * scale
    << "\" height=\"" << rows_ * cell_ * scale << "\" opacity=\"" << opacity
    << "\" preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\" "
    << "href=\"data:image/png;base64,"
    << formats::Base64(formats::EncodePng(cols_, rows_, 4, rgba_)) << "\"/>\n";
  return s.str();
}

}  // namespace hm
