#include "stages/export/images.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>
#include <stdexcept>

namespace hm::exporter {
namespace {

cv::Mat ToMat(const RgbImage& im) {
  cv::Mat m(im.rows, im.cols, CV_8UC3);
  std::copy(im.rgb.begin(), im.rgb.end(), m.data);
  return m;
}

RgbImage FromMat(const cv::Mat& m) {
  RgbImage im;
  im.rows = m.rows;
  im.cols = m.cols;
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  im.rgb.assign(c.data, c.data + static_cast<size_t>(c.rows) * c.cols * 3);
  return im;
}

}  // namespace

RgbImage ReadRgbImage(const std::string& path) {
  cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::runtime_error(path + ": cannot be read as an image");
  if (bgr.depth() != CV_8U) throw std::runtime_error(path + ": not an 8-bit image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return FromMat(rgb);
}

RgbImage FuseExposures(const std::vector<RgbImage>& bracket) {
  if (bracket.empty()) throw std::invalid_argument("exposure fusion: no images");
  if (bracket.size() == 1) return bracket.front();
  std::vector<cv::Mat> mats;
  for (const RgbImage& im : bracket) {
    if (im.rows != bracket[0].rows || im.cols != bracket[0].cols) {
      throw std::invalid_argument("exposure fusion: images of one bracket differ in size");
    }
    mats.push_back(ToMat(im));
  }
  cv::Mat fused, out;
  cv::createMergeMertens()->process(mats, fused);  // CV_32FC3, about [0, 1]
  fused.convertTo(out, CV_8UC3, 255.0);            // saturates outside [0, 255]
  return FromMat(out);
}

}  // namespace hm::exporter
