#include "stages/calibrate/outputs.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "formats/atomic_file.h"
#include "formats/csv.h"
#include "formats/ply.h"
#include "formats/yaml_util.h"
#include "stages/common/camera_model.h"

namespace hm::calibrate {
namespace {

cv::Mat MatView(const Image8& im) {
  return cv::Mat(im.rows, im.cols, im.channels == 3 ? CV_8UC3 : CV_8UC1,
                 const_cast<uint8_t*>(im.data.data()));
}

}  // namespace

Frame ReadImage(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) throw std::runtime_error(path + ": cannot read the image");
  if (m.depth() != CV_8U && m.depth() != CV_16U) {
    throw std::runtime_error(path + ": samples are neither 8- nor 16-bit unsigned");
  }
  // An alpha channel says nothing about the scene.
  if (m.channels() == 2) cv::extractChannel(m, m, 0);
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  if (m.channels() != 1 && m.channels() != 3) {
    throw std::runtime_error(path + ": " + std::to_string(m.channels()) + " channels");
  }
  Frame f;
  f.rows = m.rows;
  f.cols = m.cols;
  f.channels = m.channels();
  f.bits = m.depth() == CV_16U ? 16 : 8;
  cv::Mat m16;
  m.convertTo(m16, CV_16U);  // values unchanged
  f.data.assign(m16.ptr<uint16_t>(), m16.ptr<uint16_t>() + m16.total() * m16.channels());
  return f;
}

void WritePng(const std::string& path, const Image8& image) {
  std::vector<uint8_t> buf;
  if (!cv::imencode(".png", MatView(image), buf))
    throw std::runtime_error(path + ": PNG encoding failed");
  formats::WriteFileAtomic(path, std::string(buf.begin(), buf.end()));
}

Image8 Overlay(const Image8& fused, const Image8& camera_edges,
               const std::vector<Eigen::Vector3d>& points, const formats::Calibration& cal) {
  cv::Mat grey, bgr;
  if (fused.channels == 3) {
    cv::cvtColor(MatView(fused), grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = MatView(fused).clone();
  }
  grey *= 0.6;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  // Camera edges in cyan, LiDAR edge points in red.
  for (int u = 0; u < bgr.rows; ++u) {
    for (int v = 0; v < bgr.cols; ++v) {
      if (camera_edges.data[size_t(u) * camera_edges.cols + v]) {
        bgr.at<cv::Vec3b>(u, v) = cv::Vec3b(255, 200, 0);
      }
    }
  }
  const RingCamera cam(cal.intrinsics);
  const int radius = std::max(1, bgr.rows / 700);
  for (const auto& p : points) {
    Eigen::Vector2d uv;
    if (!cam.Project(cal.camera_from_lidar * p, &uv) || !InRing(cal.image, cal.intrinsics, uv)) {
      continue;
    }
    cv::circle(bgr, cv::Point(int(std::lround(uv[1])), int(std::lround(uv[0]))), radius,
               cv::Scalar(0, 0, 255), cv::FILLED);
  }
  Image8 out;
  out.rows = bgr.rows;
  out.cols = bgr.cols;
  out.channels = 3;
  out.data.assign(bgr.data, bgr.data + size_t(bgr.rows) * bgr.cols * 3);
  return out;
}

void WriteCurves(const std::string& csv_path, const std::string& svg_path,
                 const std::vector<CostCurve>& curves, double bandwidth_px) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& c : curves) {
    for (size_t i = 0; i < c.offsets.size(); ++i) {
      rows.push_back({c.parameter, c.unit, formats::FormatDouble(c.offsets[i]),
                      formats::FormatDouble(c.costs[i])});
    }
  }
  formats::WriteCsv(csv_path, {"parameter", "unit", "offset", "cost"}, rows);
  // Six panels, 3 × 2, each 300 × 200 px plus margins.
  const double pw = 300, ph = 200, mx = 50, my = 40;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << 3 * (pw + mx) + mx << "\" height=\""
    << 2 * (ph + my) + my << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << mx << "\" y=\"16\">cost vs offset about the result, bandwidth "
    << bandwidth_px << " px</text>\n";
  for (size_t k = 0; k < curves.size(); ++k) {
    const auto& c = curves[k];
    const double x0 = mx + double(k % 3) * (pw + mx), y0 = my + double(k / 3) * (ph + my);
    const double lo = *std::min_element(c.costs.begin(), c.costs.end());
    const double hi = std::max(lo + 1e-12, *std::max_element(c.costs.begin(), c.costs.end()));
    const double span = c.offsets.back() - c.offsets.front();
    s << "<rect x=\"" << x0 << "\" y=\"" << y0 << "\" width=\"" << pw << "\" height=\"" << ph
      << "\" fill=\"none\" stroke=\"#888\"/>\n<polyline fill=\"none\" stroke=\"#c03\" "
      << "stroke-width=\"1.5\" points=\"";
    for (size_t i = 0; i < c.offsets.size(); ++i) {
      const double x = x0 + (c.offsets[i] - c.offsets.front()) / (span > 0 ? span : 1) * pw;
      const double y = y0 + ph - (c.costs[i] - lo) / (hi - lo) * ph;
      s << x << "," << y << " ";
    }
    s << "\"/>\n<line x1=\"" << x0 + pw / 2 << "\" y1=\"" << y0 << "\" x2=\"" << x0 + pw / 2
      << "\" y2=\"" << y0 + ph << "\" stroke=\"#aaa\" stroke-dasharray=\"3,3\"/>\n"
      << "<text x=\"" << x0 << "\" y=\"" << y0 + ph + 16 << "\">" << c.parameter << " [" << c.unit
      << "] " << c.offsets.front() << " .. " << c.offsets.back() << "</text>\n"
      << "<text x=\"" << x0 + 2 << "\" y=\"" << y0 + 14 << "\">cost " << lo << " .. " << hi
      << "</text>\n";
  }
  s << "</svg>\n";
  formats::WriteFileAtomic(svg_path, s.str());
}

size_t WriteColoredCloud(const std::string& path, const std::vector<Eigen::Vector3f>& xyz,
                         const Image8& fused, const formats::Calibration& cal) {
  const RingCamera cam(cal.intrinsics);
  formats::PointCloud cloud;
  std::vector<std::array<double, 3>> rgb;
  for (const auto& pf : xyz) {
    Eigen::Vector2d uv;
    if (!cam.Project(cal.camera_from_lidar * pf.cast<double>(), &uv) ||
        !InRing(cal.image, cal.intrinsics, uv)) {
      continue;
    }
    // Bilinear sample of the BGR image.
    const int u0 = std::min(int(uv[0]), fused.rows - 2), v0 = std::min(int(uv[1]), fused.cols - 2);
    const double fu = uv[0] - u0, fv = uv[1] - v0;
    std::array<double, 3> c{0, 0, 0};
    for (int du = 0; du <= 1; ++du) {
      for (int dv = 0; dv <= 1; ++dv) {
        const double w = (du ? fu : 1 - fu) * (dv ? fv : 1 - fv);
        const int n = fused.channels;  // grey: the one value for red, green and blue
        const uint8_t* px = &fused.data[(size_t(u0 + du) * fused.cols + (v0 + dv)) * size_t(n)];
        for (int ch = 0; ch < 3; ++ch) c[size_t(ch)] += w * px[n == 3 ? 2 - ch : 0];  // BGR→RGB
      }
    }
    cloud.xyz.push_back(pf.cast<double>());
    rgb.push_back(c);
  }
  const char* names[] = {"red", "green", "blue"};
  for (int ch = 0; ch < 3; ++ch) {
    auto& f = cloud.AddField(names[ch], formats::ScalarType::kUInt8);
    for (size_t i = 0; i < rgb.size(); ++i)
      f.values[i] = std::round(std::clamp(rgb[i][size_t(ch)], 0.0, 255.0));
  }
  formats::WritePly(path, cloud);
  return cloud.size();
}

YAML::Node CoverageYaml(const RingCoverage& c, int min_points, double min_share,
                        const std::string& warning) {
  const auto r2 = [](double x) { return formats::YamlNum(std::round(x * 100) / 100); };
  YAML::Node n;
  n["definition"] =
      "ring cells (bands of the angle theta from the optical axis x azimuth sectors) holding at "
      "least min_points_per_cell projected LiDAR edge points over all views; r(theta) is "
      "extrapolated elsewhere. elevation = 90 deg - theta (camera frame)";
  n["bands"] = c.bands;
  n["sectors"] = c.sectors;
  n["min_points_per_cell"] = min_points;
  YAML::Node range(YAML::NodeType::Sequence);
  range.push_back(r2(c.theta_min_deg));
  range.push_back(r2(c.theta_max_deg));
  range.SetStyle(YAML::EmitterStyle::Flow);
  n["theta_range_deg"] = range;
  n["covered_share"] = formats::YamlNum(std::round(c.covered_share * 1000) / 1000);
  n["min_share"] = formats::YamlNum(min_share);
  YAML::Node band(YAML::NodeType::Sequence);
  if (!std::isnan(c.elevation_min_deg)) {
    band.push_back(r2(c.elevation_min_deg));
    band.push_back(r2(c.elevation_max_deg));
  }
  band.SetStyle(YAML::EmitterStyle::Flow);
  n["elevation_band_deg"] = band;
  YAML::Node bands(YAML::NodeType::Sequence), shares(YAML::NodeType::Sequence);
  YAML::Node cells(YAML::NodeType::Sequence);
  for (int b = 0; b < c.bands; ++b) {
    YAML::Node row(YAML::NodeType::Sequence);
    double share = 0;
    for (int s = 0; s < c.sectors; ++s) {
      const size_t i = size_t(b) * size_t(c.sectors) + size_t(s);
      row.push_back(c.counts[i]);
      share += c.covered[i] ? 1.0 / c.sectors : 0.0;
    }
    row.SetStyle(YAML::EmitterStyle::Flow);
    cells.push_back(row);
    bands.push_back(r2(c.BandElevationDeg(b)));
    shares.push_back(formats::YamlNum(std::round(share * 1000) / 1000));
  }
  bands.SetStyle(YAML::EmitterStyle::Flow);
  shares.SetStyle(YAML::EmitterStyle::Flow);
  n["band_elevation_deg"] = bands;
  n["band_covered_share"] = shares;
  n["cells"] = cells;
  if (!warning.empty()) n["warning"] = warning;
  return n;
}

Image8 CoverageImage(const Image8& fused, const RingCoverage& c, const formats::Calibration& cal) {
  const RingCamera cam(cal.intrinsics);
  std::vector<int> cell(size_t(fused.rows) * fused.cols, -1);
  for (int u = 0; u < fused.rows; ++u) {
    for (int v = 0; v < fused.cols; ++v) {
      Eigen::Vector3d ray;
      const Eigen::Vector2d uv(u, v);
      if (!InRing(cal.image, cal.intrinsics, uv) || !cam.Unproject(uv, &ray)) continue;
      cell[size_t(u) * fused.cols + v] = c.Cell(
          std::acos(std::clamp(ray.z() / ray.norm(), -1.0, 1.0)), std::atan2(ray.y(), ray.x()));
    }
  }
  Image8 out;
  out.rows = fused.rows;
  out.cols = fused.cols;
  out.channels = 3;
  out.data.resize(size_t(out.rows) * out.cols * 3);
  for (int u = 0; u < out.rows; ++u) {
    for (int v = 0; v < out.cols; ++v) {
      const size_t i = size_t(u) * out.cols + v;
      const uint8_t* px = &fused.data[i * size_t(fused.channels)];
      const double grey =
          fused.channels == 3 ? 0.114 * px[0] + 0.587 * px[1] + 0.299 * px[2] : double(px[0]);
      const int k = cell[i];
      const bool border = k >= 0 && ((v + 1 < out.cols && cell[i + 1] != k) ||
                                     (u + 1 < out.rows && cell[i + size_t(out.cols)] != k));
      double bgr[3] = {0.8 * grey, 0.8 * grey, 0.8 * grey};
      if (k >= 0) {
        const double tint[3] = {0, c.covered[size_t(k)] ? 200.0 : 0,
                                c.covered[size_t(k)] ? 0 : 220.0};
        for (int ch = 0; ch < 3; ++ch) bgr[ch] = border ? 30 : 0.65 * bgr[ch] + 0.35 * tint[ch];
      }
      for (int ch = 0; ch < 3; ++ch) out.data[3 * i + size_t(ch)] = uint8_t(std::lround(bgr[ch]));
    }
  }
  return out;
}

}  // namespace hm::calibrate
