// The XML section of an E57 file (ASTM E2807 section 8): e57Root, data3D and the prototype of
// each scan's points, read with pugixml. Only what the point reader needs is taken.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <pugixml.hpp>

#include "formats/e57_internal.h"
#include "formats/e57_schema.h"
#include "formats/error.h"

namespace hm::formats::e57 {
namespace {

class Xml {
 public:
  Xml(const std::string& path, const std::string& text) : path_(path), text_(text) {}

  int Line(const pugi::xml_node& n) const {
    const ptrdiff_t off = n.offset_debug();
    if (off < 0) return 0;
    return 1 +
           int(std::count(text_.begin(),
                          text_.begin() + std::min<ptrdiff_t>(off, ptrdiff_t(text_.size())), '\n'));
  }
  [[noreturn]] void Fail(const pugi::xml_node& n, const std::string& msg) const {
    throw FormatError(path_, 0, "XML line " + std::to_string(Line(n)) + ": " + msg);
  }
  static std::string Type(const pugi::xml_node& n) { return n.attribute("type").value(); }
  static std::string Trim(const char* s) {
    std::string t = s;
    const auto b = t.find_first_not_of(" \t\r\n"), e = t.find_last_not_of(" \t\r\n");
    return b == std::string::npos ? std::string() : t.substr(b, e - b + 1);
  }
  // An Integer written as text or attribute; empty = `fallback` (the standard's default 0).
  int64_t Int(const pugi::xml_node& n, const char* text, int64_t fallback,
              const std::string& what) const {
    const std::string t = Trim(text);
    if (t.empty()) return fallback;
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (errno != 0 || end != t.c_str() + t.size())
      Fail(n, what + ": '" + t + "' is not an integer");
    return int64_t(v);
  }
  double Real(const pugi::xml_node& n, const char* text, double fallback,
              const std::string& what) const {
    const std::string t = Trim(text);
    if (t.empty()) return fallback;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || std::isnan(v)) {
      Fail(n, what + ": '" + t + "' is not a number");
    }
    return v;
  }
  // The value of a Float, Integer or ScaledInteger element.
  double Number(const pugi::xml_node& n, const std::string& what) const {
    const std::string type = Type(n);
    if (type == "Float") return Real(n, n.text().get(), 0.0, what);
    if (type == "Integer") return double(Int(n, n.text().get(), 0, what));
    if (type == "ScaledInteger") {
      const double scale = Real(n, n.attribute("scale").value(), 1.0, what + " scale");
      const double offset = Real(n, n.attribute("offset").value(), 0.0, what + " offset");
      return double(Int(n, n.text().get(), 0, what)) * scale + offset;
    }
    Fail(n, what + ": type '" + type + "' is not a number");
  }
  double ChildNumber(const pugi::xml_node& parent, const char* name, double fallback,
                     const std::string& where) const {
    const pugi::xml_node c = parent.child(name);
    return c ? Number(c, where + "." + name) : fallback;
  }
  std::string ChildString(const pugi::xml_node& parent, const char* name) const {
    const pugi::xml_node c = parent.child(name);
    return c ? Trim(c.text().get()) : std::string();
  }

 private:
  const std::string& path_;
  const std::string& text_;
};

FieldDesc ParseField(const Xml& x, const pugi::xml_node& n, const std::string& where) {
  FieldDesc f;
  f.name = n.name();
  f.line = x.Line(n);
  const std::string type = Xml::Type(n);
  const std::string what = where + "." + f.name;
  if (type == "Float") {
    f.kind = FieldDesc::Kind::kFloat;
    const std::string precision = n.attribute("precision").value();
    if (!precision.empty() && precision != "single" && precision != "double") {
      x.Fail(n, what + ": precision '" + precision + "' is neither single nor double");
    }
    f.single = precision == "single";
    f.bits = f.single ? 32 : 64;
    f.float_min = x.Real(n, n.attribute("minimum").value(), f.float_min, what + " minimum");
    f.float_max = x.Real(n, n.attribute("maximum").value(), f.float_max, what + " maximum");
    return f;
  }
  if (type == "Integer" || type == "ScaledInteger") {
    f.kind = type == "Integer" ? FieldDesc::Kind::kInteger : FieldDesc::Kind::kScaledInteger;
    f.min = x.Int(n, n.attribute("minimum").value(), f.min, what + " minimum");
    f.max = x.Int(n, n.attribute("maximum").value(), f.max, what + " maximum");
    if (f.min > f.max) x.Fail(n, what + ": minimum > maximum");
    if (f.kind == FieldDesc::Kind::kScaledInteger) {
      f.scale = x.Real(n, n.attribute("scale").value(), 1.0, what + " scale");
      f.offset = x.Real(n, n.attribute("offset").value(), 0.0, what + " offset");
      if (f.scale == 0.0 || !std::isfinite(f.scale)) x.Fail(n, what + ": scale must be nonzero");
    }
    f.bits = BitsForRange(f.min, f.max);
    return f;
  }
  if (type == "String") x.Fail(n, what + ": String fields in point records are not supported");
  x.Fail(n, what + ": type '" + type + "' is not supported in a point record (nested?)");
}

std::optional<std::pair<double, double>> Limits(const Xml& x, const pugi::xml_node& limits,
                                                const std::string& min_name,
                                                const std::string& max_name,
                                                const std::string& where) {
  if (!limits || !limits.child(min_name.c_str()) || !limits.child(max_name.c_str())) {
    return std::nullopt;
  }
  return std::make_pair(x.ChildNumber(limits, min_name.c_str(), 0.0, where),
                        x.ChildNumber(limits, max_name.c_str(), 0.0, where));
}

ScanDesc ParseScan(const Xml& x, const pugi::xml_node& s, size_t index) {
  ScanDesc d;
  const std::string where = "data3D[" + std::to_string(index) + "]";
  d.info.guid = x.ChildString(s, "guid");
  d.info.name = x.ChildString(s, "name");
  d.info.description = x.ChildString(s, "description");
  d.info.sensor_vendor = x.ChildString(s, "sensorVendor");
  d.info.sensor_model = x.ChildString(s, "sensorModel");
  d.info.sensor_serial = x.ChildString(s, "sensorSerialNumber");
  if (const pugi::xml_node pose = s.child("pose")) {
    const std::string pw = where + ".pose";
    if (const pugi::xml_node r = pose.child("rotation")) {
      Eigen::Quaterniond q(x.ChildNumber(r, "w", 0.0, pw + ".rotation"),
                           x.ChildNumber(r, "x", 0.0, pw + ".rotation"),
                           x.ChildNumber(r, "y", 0.0, pw + ".rotation"),
                           x.ChildNumber(r, "z", 0.0, pw + ".rotation"));
      // Writers print quaternions with finite precision; a clearly non-unit one is an error.
      if (std::abs(q.norm() - 1.0) > 1e-3) {
        x.Fail(r, pw + ".rotation: quaternion norm " + std::to_string(q.norm()) + " is not 1");
      }
      d.info.file_from_scan.linear() = q.normalized().toRotationMatrix();
    }
    if (const pugi::xml_node t = pose.child("translation")) {
      d.info.file_from_scan.translation() =
          Eigen::Vector3d(x.ChildNumber(t, "x", 0.0, pw + ".translation"),
                          x.ChildNumber(t, "y", 0.0, pw + ".translation"),
                          x.ChildNumber(t, "z", 0.0, pw + ".translation"));
    }
  }
  if (const pugi::xml_node a = s.child("acquisitionStart")) {
    d.acquisition_start = x.ChildNumber(a, "dateTimeValue", 0.0, where + ".acquisitionStart");
  }
  d.intensity_limits = Limits(x, s.child("intensityLimits"), "intensityMinimum", "intensityMaximum",
                              where + ".intensityLimits");
  const char* colours[3] = {"Red", "Green", "Blue"};
  for (int c = 0; c < 3; ++c) {
    d.color_limits[c] =
        Limits(x, s.child("colorLimits"), std::string("color") + colours[c] + "Minimum",
               std::string("color") + colours[c] + "Maximum", where + ".colorLimits");
  }
  const pugi::xml_node points = s.child("points");
  if (!points) x.Fail(s, where + ": no points element");
  if (Xml::Type(points) != "CompressedVector") {
    x.Fail(points, where + ".points: type '" + Xml::Type(points) + "', expected CompressedVector");
  }
  d.line = x.Line(points);
  const pugi::xml_attribute off = points.attribute("fileOffset");
  const pugi::xml_attribute count = points.attribute("recordCount");
  if (!off || !count) x.Fail(points, where + ".points: fileOffset and recordCount are required");
  const int64_t o = x.Int(points, off.value(), -1, where + ".points fileOffset");
  const int64_t c = x.Int(points, count.value(), -1, where + ".points recordCount");
  if (o < 0 || c < 0) x.Fail(points, where + ".points: negative fileOffset or recordCount");
  d.file_offset = uint64_t(o);
  d.info.record_count = uint64_t(c);
  const pugi::xml_node proto = points.child("prototype");
  if (!proto) x.Fail(points, where + ".points: no prototype");
  for (const pugi::xml_node f : proto.children()) {
    if (f.type() != pugi::node_element) continue;
    d.fields.push_back(ParseField(x, f, where + ".points.prototype"));
    d.info.fields.push_back(d.fields.back().name);
  }
  for (const pugi::xml_node codec : points.child("codecs").children()) {
    if (codec.type() != pugi::node_element) continue;
    x.Fail(codec, where + ".points.codecs: only the default bitPackCodec is supported");
  }
  auto has = [&d](const char* n) {
    return std::find(d.info.fields.begin(), d.info.fields.end(), n) != d.info.fields.end();
  };
  const bool cart = has("cartesianX") && has("cartesianY") && has("cartesianZ");
  const bool sph = has("sphericalRange") && has("sphericalAzimuth") && has("sphericalElevation");
  if (!cart && !sph) {
    x.Fail(proto, where +
                      ".points.prototype: neither cartesianX/Y/Z nor sphericalRange/"
                      "Azimuth/Elevation");
  }
  d.info.spherical = !cart;
  d.info.has_intensity = has("intensity");
  d.info.has_color = has("colorRed") && has("colorGreen") && has("colorBlue");
  d.info.has_time = has("timeStamp");
  d.info.has_row_column = has("rowIndex") && has("columnIndex");
  return d;
}

}  // namespace

std::pair<double, double> FieldDesc::ValueRange() const {
  if (kind == Kind::kFloat) return {float_min, float_max};
  if (kind == Kind::kInteger) return {double(min), double(max)};
  const double a = double(min) * scale + offset, b = double(max) * scale + offset;
  return {std::min(a, b), std::max(a, b)};
}

FileDesc ParseE57Xml(const std::string& path, const std::string& xml) {
  pugi::xml_document doc;
  const pugi::xml_parse_result ok =
      doc.load_buffer(xml.data(), xml.size(), pugi::parse_default, pugi::encoding_utf8);
  if (!ok) {
    const int line =
        1 + int(std::count(xml.begin(), xml.begin() + std::min<ptrdiff_t>(ok.offset, xml.size()),
                           '\n'));
    throw FormatError(path, 0,
                      "XML line " + std::to_string(line) + ": malformed XML: " + ok.description());
  }
  Xml x(path, xml);
  const pugi::xml_node root = doc.document_element();
  if (std::string(root.name()) != "e57Root") {
    x.Fail(root, "root element is '" + std::string(root.name()) + "', expected e57Root");
  }
  FileDesc f;
  f.guid = x.ChildString(root, "guid");
  f.coordinate_metadata = x.ChildString(root, "coordinateMetadata");
  if (const pugi::xml_node t = root.child("creationDateTime")) {
    if (t.child("dateTimeValue")) {
      f.creation_gps_time = x.ChildNumber(t, "dateTimeValue", 0.0, "creationDateTime");
    }
  }
  for (const pugi::xml_node i : root.child("images2D").children("vectorChild")) {
    (void)i;
    ++f.images2d;
  }
  const pugi::xml_node data3d = root.child("data3D");
  size_t index = 0;
  for (const pugi::xml_node s : data3d.children("vectorChild")) {
    f.scans.push_back(ParseScan(x, s, index++));
  }
  if (f.scans.empty()) {
    x.Fail(data3d ? data3d : root, "no data3D scan: the file holds no point cloud");
  }
  return f;
}

}  // namespace hm::formats::e57
