#include "pipeline/convert.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>

#include "formats/draco_io.h"
#include "formats/e57.h"
#include "formats/error.h"
#include "formats/las.h"
#include "formats/pcd.h"
#include "formats/ply.h"
#include "formats/ptx.h"
#include "stages/common/cli.h"

namespace hm::pipeline {
namespace {

using formats::PointCloud;
using formats::ScalarType;

double TypeMax(ScalarType t) {
  switch (t) {
    case ScalarType::kInt8:
      return 127.0;
    case ScalarType::kUInt8:
      return 255.0;
    case ScalarType::kInt16:
      return 32767.0;
    case ScalarType::kUInt16:
      return 65535.0;
    case ScalarType::kInt32:
      return 2147483647.0;
    case ScalarType::kUInt32:
      return 4294967295.0;
    default:
      return 1.0;  // floats are taken as they are
  }
}

// A field of the common cloud in its on-disk type for the writers below.
std::vector<double> Scaled(const formats::ScalarField* f, double scale, double max) {
  std::vector<double> v(f->values.size());
  for (size_t i = 0; i < v.size(); ++i)
    v[i] = std::round(std::clamp(f->values[i] * scale, 0.0, max));
  return v;
}

PointCloud ReadE57Cloud(const std::string& path, std::vector<std::string>* notes) {
  formats::E57Data d = formats::ReadE57(path);
  *notes = d.notes;
  notes->push_back(path + ": " + std::to_string(d.scans.size()) +
                   " data3D scan(s) merged, each with its pose");
  return CommonCloud(d.cloud);
}

void WriteE57Cloud(const std::string& path, const PointCloud& c, const ConvertOptions& o) {
  formats::E57WriteOptions w;
  w.resolution_m = o.e57_resolution_m;
  formats::E57ScanData s;
  s.name = "hybridmap convert";
  s.xyz = c.xyz;
  if (const auto* f = c.Find("intensity")) s.intensity.assign(f->values.begin(), f->values.end());
  const formats::ScalarField* rgb[3] = {c.Find("red"), c.Find("green"), c.Find("blue")};
  if (rgb[0] && rgb[1] && rgb[2]) {
    s.rgb.resize(c.size());
    for (size_t i = 0; i < c.size(); ++i) {
      for (int k = 0; k < 3; ++k) s.rgb[i][k] = uint8_t(std::lround(rgb[k]->values[i] / 257.0));
    }
  }
  if (const auto* f = c.Find("time")) s.time = f->values;
  formats::E57Writer writer(path, w);
  writer.AddScan(s);
  writer.Close();
}

// LAS, or LAZ when `laz` (the same records, LASzip-compressed in chunks).
void WriteLasOrLaz(const std::string& path, const PointCloud& c, const ConvertOptions& o,
                   bool laz) {
  PointCloud out;
  out.xyz = c.xyz;
  if (const auto* f = c.Find("intensity")) {
    out.fields.push_back({"intensity", ScalarType::kUInt16, Scaled(f, 65535.0, 65535.0)});
  }
  for (const char* n : {"red", "green", "blue"}) {
    if (const auto* f = c.Find(n)) out.fields.push_back({n, ScalarType::kUInt16, f->values});
  }
  if (const auto* f = c.Find("time"))
    out.fields.push_back({"gps_time", ScalarType::kFloat64, f->values});
  formats::LasWriteOptions w;
  w.scale = o.las_scale_m;
  w.generating_software = "hybridmap convert";
  if (laz) w.laz_chunk_points = static_cast<uint32_t>(o.laz_chunk_points);
  formats::WriteLas(path, out, w);
}

PointCloud ForPlyOrDraco(const PointCloud& c) {
  PointCloud out;
  out.xyz = c.xyz;
  out.position_type = ScalarType::kFloat64;
  if (const auto* f = c.Find("intensity"))
    out.fields.push_back({"intensity", ScalarType::kFloat32, f->values});
  for (const char* n : {"red", "green", "blue"}) {
    if (const auto* f = c.Find(n))
      out.fields.push_back({n, ScalarType::kUInt8, Scaled(f, 1.0 / 257.0, 255.0)});
  }
  if (const auto* f = c.Find("time"))
    out.fields.push_back({"time", ScalarType::kFloat64, f->values});
  return out;
}

void WriteDracoCloud(const std::string& path, const PointCloud& c, const ConvertOptions& o) {
  formats::DracoWriteOptions w;
  w.max_position_error = o.draco_max_error_m;
  w.compression_level = o.draco_compression_level;
  formats::WriteDraco(path, ForPlyOrDraco(c), w);
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char ch) { return std::tolower(ch); });
  return s;
}

const CloudFormat* Find(const std::string& path) {
  const std::string p = Lower(path);
  for (const CloudFormat& f : CloudFormats()) {
    if (p.size() > f.extension.size() &&
        p.compare(p.size() - f.extension.size(), f.extension.size(), f.extension) == 0)
      return &f;
  }
  return nullptr;
}

std::string FormatList(bool readers) {
  std::string s;
  for (const CloudFormat& f : CloudFormats()) {
    if (readers ? bool(f.read) : bool(f.write)) s += (s.empty() ? "" : ", ") + f.extension;
  }
  return s;
}

}  // namespace

void ConvertOptions::Bind(OptionBinder& b) {
  b.Double("las_scale_m", &las_scale_m, "m", "LAS coordinate step", 1e-9, 1.0);
  b.Double("e57_resolution_m", &e57_resolution_m, "m", "E57 ScaledInteger coordinate step", 1e-9,
           1.0);
  b.Double("draco_max_error_m", &draco_max_error_m, "m", "Draco position error bound", 1e-9, 1.0);
  b.Int("draco_compression_level", &draco_compression_level, "",
        "Draco 0 (fastest) .. 10 (smallest)", 0, 10);
  b.Int("laz_chunk_points", &laz_chunk_points, "points", "points per LAZ chunk", 1, 10000000);
}

const std::vector<CloudFormat>& CloudFormats() {
  static const std::vector<CloudFormat> kFormats = {
      {".e57", "E57 (ASTM E2807; every data3D scan, poses applied)", ReadE57Cloud, WriteE57Cloud},
      {".ptx", "Leica PTX (every scan, header matrices applied)",
       [](const std::string& p, std::vector<std::string>*) {
         return CommonCloud(formats::ReadPtx(p).cloud);
       },
       nullptr},
      {".las", "ASPRS LAS 1.4 (PDRF 7 written)",
       [](const std::string& p, std::vector<std::string>*) {
         return CommonCloud(formats::ReadLas(p).cloud);
       },
       [](const std::string& p, const PointCloud& c, const ConvertOptions& o) {
         WriteLasOrLaz(p, c, o, false);
       }},
      {".laz", "LAZ: LASzip-compressed LAS 1.4 (PDRF 7 written)",
       [](const std::string& p, std::vector<std::string>*) {
         return CommonCloud(formats::ReadLas(p).cloud);
       },
       [](const std::string& p, const PointCloud& c, const ConvertOptions& o) {
         WriteLasOrLaz(p, c, o, true);
       }},
      {".ply", "binary PLY (float64 positions)",
       [](const std::string& p, std::vector<std::string>*) {
         return CommonCloud(formats::ReadPly(p).cloud);
       },
       [](const std::string& p, const PointCloud& c, const ConvertOptions&) {
         formats::WritePly(p, ForPlyOrDraco(c));
       }},
      {".pcd", "PCL PCD",
       [](const std::string& p, std::vector<std::string>*) {
         return CommonCloud(formats::ReadPcd(p));
       },
       nullptr},
      {".drc", "Google Draco",
       [](const std::string& p, std::vector<std::string>*) {
         return CommonCloud(formats::ReadDraco(p).cloud);
       },
       WriteDracoCloud},
  };
  return kFormats;
}

PointCloud CommonCloud(const PointCloud& in) {
  PointCloud out;
  out.xyz = in.xyz;
  out.position_type = ScalarType::kFloat64;
  if (const auto* f = in.Find("intensity")) {
    const double m = TypeMax(f->type);
    std::vector<double> v(f->values.size());
    for (size_t i = 0; i < v.size(); ++i) v[i] = f->values[i] / m;
    out.fields.push_back({"intensity", ScalarType::kFloat64, std::move(v)});
  }
  const formats::ScalarField* rgb[3] = {in.Find("red"), in.Find("green"), in.Find("blue")};
  const formats::ScalarField* packed = in.Find("rgb");
  if (rgb[0] && rgb[1] && rgb[2]) {
    for (int k = 0; k < 3; ++k) {
      const bool is_float =
          rgb[k]->type == ScalarType::kFloat32 || rgb[k]->type == ScalarType::kFloat64;
      double hi = 0;
      for (double x : rgb[k]->values) hi = std::max(hi, x);
      const double scale = rgb[k]->type == ScalarType::kUInt16 ? 1.0
                           : is_float && hi <= 1.0             ? 65535.0
                           : is_float                          ? 1.0
                                                               : 257.0;
      std::vector<double> v(rgb[k]->values.size());
      for (size_t i = 0; i < v.size(); ++i)
        v[i] = std::round(std::clamp(rgb[k]->values[i] * scale, 0.0, 65535.0));
      out.fields.push_back({k == 0   ? "red"
                            : k == 1 ? "green"
                                     : "blue",
                            ScalarType::kUInt16, std::move(v)});
    }
  } else if (packed && packed->type == ScalarType::kFloat32) {
    // PCL packs 8-bit r, g, b into the bytes of a float32 (0x00RRGGBB).
    std::vector<double> c[3];
    for (double x : packed->values) {
      const float f = float(x);
      uint32_t u;
      std::memcpy(&u, &f, 4);
      for (int k = 0; k < 3; ++k) c[k].push_back(257.0 * double((u >> (16 - 8 * k)) & 0xFF));
    }
    out.fields.push_back({"red", ScalarType::kUInt16, std::move(c[0])});
    out.fields.push_back({"green", ScalarType::kUInt16, std::move(c[1])});
    out.fields.push_back({"blue", ScalarType::kUInt16, std::move(c[2])});
  }
  for (const char* n : {"time", "gps_time", "t", "timestamp"}) {
    if (const auto* f = in.Find(n)) {
      out.fields.push_back({"time", ScalarType::kFloat64, f->values});
      break;
    }
  }
  return out;
}

int RunConvert(int argc, char** argv) {
  CLI::App app("Convert a point cloud between formats, chosen by extension (reads " +
                   FormatList(true) + "; writes " + FormatList(false) + ")",
               "hybridmap convert");
  std::string in_path, out_path;
  std::vector<std::string> config_files, sets;
  app.add_option("in", in_path, "Input cloud")->required();
  app.add_option("out", out_path, "Output cloud (written to a temporary file, then renamed)")
      ->required();
  app.add_option("--config", config_files, "YAML file(s) with a convert: section")
      ->check(CLI::ExistingFile);
  app.add_option("--set", sets, "Override one key: convert.key=value");
  std::string formats_text;
  for (const CloudFormat& f : CloudFormats()) {
    formats_text += "  " + f.extension + "  " + f.name + (f.read ? " [read]" : "") +
                    (f.write ? " [write]" : "") + "\n";
  }
  ConvertOptions help_opts;
  app.footer(
      "\nFormats:\n" + formats_text +
      "\nKept: xyz (float64), intensity, colour and time where both formats have them; several\n"
      "E57 scans are merged in the file's frame, each with its pose applied.\n\nOptions "
      "(configs/defaults.yaml, section convert):\n" +
      OptionsHelp("convert", &help_opts) +
      "\nPrints the point count and the bounding box.\n"
      "Exit codes: 0 ok, 1 unreadable input or write error (the file and the reason), 2 usage.\n");
  if (const int rc = ParseCommandLine(app, argc, argv); rc >= 0) return rc;
  ConvertOptions opts;
  try {
    BindOptions("convert", ResolveSection("convert", config_files, sets), &opts);
  } catch (const ConfigError& e) {
    std::cerr << "convert: " << e.what() << "\n";
    return 2;
  }
  const CloudFormat* in = Find(in_path);
  const CloudFormat* out = Find(out_path);
  if (!in || !in->read) {
    std::cerr << "convert: " << in_path << ": cannot read this extension (reads "
              << FormatList(true) << ")\n";
    return 2;
  }
  if (!out || !out->write) {
    std::cerr << "convert: " << out_path << ": cannot write this extension (writes "
              << FormatList(false) << ")\n";
    return 2;
  }
  try {
    std::vector<std::string> notes;
    const PointCloud cloud = in->read(in_path, &notes);
    for (const auto& n : notes) std::cerr << "convert: " << n << "\n";
    out->write(out_path, cloud, opts);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(NAN), hi = lo;
    if (!cloud.xyz.empty()) lo = hi = cloud.xyz[0];
    for (const auto& p : cloud.xyz) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    std::string kept;
    for (const auto& f : cloud.fields) kept += " " + f.name;
    std::cout.precision(12);
    std::cout << "convert: " << in_path << " -> " << out_path << ": " << cloud.size()
              << " points; bbox [" << lo.x() << ", " << lo.y() << ", " << lo.z() << "] .. ["
              << hi.x() << ", " << hi.y() << ", " << hi.z() << "] m; fields: xyz" << kept << "\n";
  } catch (const std::exception& e) {
    std::cerr << "convert: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace hm::pipeline
