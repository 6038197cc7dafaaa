// PNG encoding (decoded by OpenCV, an independent reader) and the SVG cell raster: a painted
// cell lands on the pixel and at the drawing position of the <rect> it replaces.
#include "stages/common/cell_raster.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "formats/png.h"

namespace hm {
namespace {

std::string Unbase64(const std::string& in) {
  const std::string k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned acc = 0;
  int bits = 0;
  for (char c : in) {
    const size_t v = k.find(c);
    if (v == std::string::npos) break;  // '=' padding
    acc = (acc << 6) | unsigned(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(char((acc >> bits) & 0xff));
    }
  }
  return out;
}

cv::Mat Decode(const std::string& png) {
  const std::vector<uchar> buf(png.begin(), png.end());
  return cv::imdecode(buf, cv::IMREAD_UNCHANGED);
}

TEST(Png, OpenCvDecodesGreyRgbAndRgba) {
  for (int ch : {1, 3, 4}) {
    const int w = 7, h = 5;
    std::vector<uint8_t> px(size_t(w * h * ch));
    for (size_t i = 0; i < px.size(); ++i) px[i] = uint8_t(i * 37 % 251);
    const cv::Mat m = Decode(formats::EncodePng(w, h, ch, px));
    ASSERT_EQ(m.cols, w);
    ASSERT_EQ(m.rows, h);
    ASSERT_EQ(m.channels(), ch);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        for (int c = 0; c < ch; ++c) {
          // OpenCV orders colour channels BGR(A).
          const int cv_c = ch == 1 ? 0 : (c == 3 ? 3 : 2 - c);
          EXPECT_EQ(m.ptr<uint8_t>(y)[x * ch + cv_c], px[size_t((y * w + x) * ch + c)]);
        }
      }
    }
  }
  EXPECT_THROW(formats::EncodePng(2, 2, 3, std::vector<uint8_t>(11)), std::invalid_argument);
  EXPECT_EQ(formats::Base64("Man"), "TWFu");
  EXPECT_EQ(formats::Base64("Ma"), "TWE=");
}

TEST(CellRaster, PaintedCellIsWhereItsRectWas) {
  // Cells of 0.5 m over x ∈ [-1, 1.2], y ∈ [2, 3.1]; the drawing maps (x, y) to
  // ((x + 2) · 10, (4 − y) · 10) px.
  CellRaster r(Eigen::Vector2d(-1, 2), Eigen::Vector2d(1.2, 3.1), 0.5);
  EXPECT_EQ(r.cols(), 5);         // columns -2 … 2
  EXPECT_EQ(r.rows(), 3);         // rows of y 2 … 3.5
  r.Paint(0.7, 2.2, 10, 20, 30);  // grid column 1 (x 0.5 … 1) = pixel 3; y 2 … 2.5: bottom row
  r.Paint(99, 99, 1, 1, 1);       // outside: ignored
  const std::string svg = r.SvgImage(-2, 4, 10);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      svg, m,
      std::regex("x=\"([-0-9.]+)\" y=\"([-0-9.]+)\" width=\"([0-9.]+)\" height=\"([0-9.]+)\"")));
  EXPECT_DOUBLE_EQ(std::stod(m[1]), 10.0);  // x = -1 → (−1 + 2) · 10
  EXPECT_DOUBLE_EQ(std::stod(m[2]), 5.0);   // top y = 3.5 → (4 − 3.5) · 10
  EXPECT_DOUBLE_EQ(std::stod(m[3]), 25.0);
  EXPECT_DOUBLE_EQ(std::stod(m[4]), 15.0);
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("base64,([A-Za-z0-9+/=]+)\"")));
  const cv::Mat img = Decode(Unbase64(m[1]));
  ASSERT_EQ(img.cols, 5);
  ASSERT_EQ(img.rows, 3);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 5; ++x) {
      const cv::Vec4b p = img.at<cv::Vec4b>(y, x);
      if (x == 3 && y == 2) {
        EXPECT_EQ(p, cv::Vec4b(30, 20, 10, 255));
      } else {
        EXPECT_EQ(p[3], 0) << x << "," << y;  // transparent
      }
    }
  }
}

}  // namespace
}  // namespace hm
