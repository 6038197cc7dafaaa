// The export stage adapter: options, the run function, and what it writes to W/export/.
#include <algorithm>
#include <chrono>

#include "stages/export/export.h"
#include "stages/export/georef.h"
#include "stages/export/images.h"
#include "stages/export/inputs.h"
#include "stages/export/point_order.h"
#include "stages/export/scans_e57.h"

namespace hm::exporter {

void ExportOptions::Bind(OptionBinder& b) {
  b.Bool("colorize", &colorize, "Colour points from the images (false: every point flagged)");
  b.Double("max_time_offset_s", &max_time_offset_s, "s",
           "A mobile-run image colours points captured at most this long before or after it", 0,
           1e6);
  b.Bool("use_station_images", &use_station_images,
         "Colour with the station images when W/fine/stations.yaml gives their poses");
  b.String("bracket_fusion", &bracket_fusion,
           "How a station state's exposure bracket becomes one image: radiometric merge at the "
           "middle exposure, Mertens exposure fusion, or the middle exposure alone",
           {"radiometric", "mertens", "middle"});
  b.Double("response_gamma", &response_gamma, "",
           "Camera encoding gamma (DN = 255 (E t)^(1/gamma)) for the radiometric merge", 0.1, 10);
  b.Double("min_range_m", &color.min_range_m, "m",
           "Points closer to the camera are neither coloured nor occluders (the rig)", 0, 100);
  b.Double("max_range_m", &color.max_range_m, "m", "Points farther are not coloured by an image", 0,
           1000);
  b.Double("zbuffer_cell_px", &color.zbuffer_cell_px, "px", "Edge of a z-buffer cell", 0.25, 64);
  b.Double("point_radius_m", &color.point_radius_m, "m",
           "Surface radius one map point covers in the z-buffer (about half the point spacing)",
           0.001, 1);
  b.Int("max_splat_cells", &color.max_splat_cells, "cells",
        "Largest splat radius in the z-buffer (bounds the cost of very near points)", 0, 256);
  b.Double("depth_tolerance_m", &color.depth_tolerance_m, "m",
           "A point at most this far behind the nearest depth of its cell is visible", 0, 10);
  b.Double("max_incidence_deg", &color.max_incidence_deg, "deg",
           "Steepest surface (angle between its normal and the view ray) the depth test allows "
           "for",
           0, 88);
  b.Int("blend_views", &color.blend_views, "images",
        "Best-resolved samples averaged per point (1 = the best image only)", 1, 16);
  b.Double("ring_margin_px", &color.ring_margin_px, "px",
           "Samples this close to the ring mask's edges are not used", 0, 500);
  b.Int("min_occluder_neighbors", &color.min_occluder_neighbors, "points",
        "A map point with fewer neighbours (itself included) within 6 point radii occludes "
        "nothing in the depth test (LiDAR mixed returns)",
        1, 12);
  b.Double("blend_gate_dn", &color.blend_gate_dn, "DN",
           "Samples differing from the best-resolved one by more than this in a channel are "
           "not blended",
           0, 255);
  b.Doubles("uncolored_rgb", &uncolored_rgb, "8-bit",
            "Fill colour of points no image sees (they are also flagged)", 3, 3, 0, 255);
  b.String("wkt_version", &wkt_version, "WKT dialect of the CRS in LAS and Draco",
           {"wkt1", "wkt2"});
  b.String("ply_position", &ply_position,
           "PLY positions: double (absolute) or float (minus "
           "deliverables.json's offset)",
           {"double", "float"});
  b.Double("las_scale_m", &out.las_scale_m, "m", "LAS coordinate step", 1e-6, 1);
  b.Double("las_intensity_scale", &out.las_intensity_scale, "",
           "LAS intensity = map intensity x this, clamped to 0..65535", 0, 65535);
  b.Bool("write_las", &out.write_las, "Also write map.las (uncompressed) beside map.laz");
  b.Bool("spatial_order", &out.spatial_order,
         "Write each scan's points along a Morton curve (near neighbours in sequence: LAZ about "
         "halves) rather than in the map's order");
  b.Int("laz_chunk_points", &out.laz_chunk_points, "points",
        "Points per LAZ chunk, each compressed on its own (in parallel)", 2, 10000000);
  b.Double("draco_max_error_m", &out.draco_max_error_m, "m",
           "Draco position error bound (used when draco_position_bits is 0)", 1e-6, 10);
  b.Int("draco_position_bits", &out.draco_position_bits, "bits",
        "Draco position quantization; 0 = the fewest bits within draco_max_error_m", 0, 30);
  b.Int("draco_compression_level", &out.draco_compression_level, "",
        "Draco effort: 0 fastest .. 10 smallest", 0, 10);
  b.Double("e57_resolution_m", &out.e57_resolution_m, "m", "scans.e57 coordinate step", 1e-9, 1);
}

bool ExportOptions::Check(std::string* why) const {
  if (!CheckColorizeOptions(color, why)) return false;
  for (double c : uncolored_rgb) {
    if (c != std::floor(c)) {
      *why = "uncolored_rgb must hold integers 0..255";
      return false;
    }
  }
  return true;
}

namespace {

// One view's image: a single image, or a bracket merged as `o.bracket_fusion` says.
RgbImage LoadView(const ViewSpec& v, const ExportOptions& o) {
  if (v.paths.size() == 1) return ReadRgbImage(v.paths[0]);
  std::vector<size_t> order(v.paths.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return v.exposure_us[a] < v.exposure_us[b]; });
  const size_t middle = order[order.size() / 2];
  if (o.bracket_fusion == "middle") return ReadRgbImage(v.paths[middle]);
  std::vector<RgbImage> bracket;
  for (const auto& p : v.paths) bracket.push_back(ReadRgbImage(p));
  if (o.bracket_fusion == "mertens") return FuseExposures(bracket);
  return MergeRadiometric(bracket, v.exposure_us, o.response_gamma, v.exposure_us[middle]);
}

void Run(const StageOptions& base, RunContext& ctx) {
  const auto& o = static_cast<const ExportOptions&>(base);
  const auto t0 = std::chrono::steady_clock::now();
  ExportInputs in = ReadExportInputs(ctx, o);
  ctx.log().info("{} map: {} points; {} image views ({} mobile images outside the trajectory)",
                 in.map_source, in.xyz.size(), in.views.size(), in.images_outside_trajectory);

  ColorizeResult col;
  col.rgb.assign(in.xyz.size() * 3, 0);
  col.colored.assign(in.xyz.size(), 0);
  if (o.colorize && in.views.empty()) {
    ctx.log().warn("no image has a pose: every point stays uncoloured (flagged)");
  }
  if (o.colorize) {
    Colorizer colorizer(in.xyz, in.time, in.cal, o.color);
    Progress progress(&ctx.log(), "colorize", in.views.size());
    size_t skipped = 0;
    for (const ViewSpec& v : in.views) {
      // A mobile image's window may hold no point of a fine map (its points are the stations'):
      // such a view would colour nothing, so its images are not even read.
      if (!colorizer.HasPointsInWindow(v.view)) {
        ctx.log().debug("{}: no map point captured within {} s of it, skipped", v.label,
                        o.max_time_offset_s);
        ++skipped;
        progress.Tick();
        continue;
      }
      try {
        const size_t got = colorizer.AddView(v.view, LoadView(v, o));
        ctx.log().debug("{}: {} samples", v.label, got);
      } catch (const std::exception& e) {
        throw DataError(v.label + " (" + v.paths.front() + "): " + e.what());
      }
      progress.Tick();
    }
    progress.Done();
    if (skipped > 0) {
      ctx.log().info("{} of {} views skipped: no map point was captured within {} s of them",
                     skipped, in.views.size(), o.max_time_offset_s);
    }
    col = colorizer.Finish();
  } else {
    ctx.log().warn("colorize is off: every point is flagged uncoloured");
  }

  const Georeferencer geo(in.meta.georeference);
  CrsInfo crs;
  crs.georeferenced = geo.georeferenced();
  if (crs.georeferenced) {
    crs.crs = in.meta.georeference.crs;
    crs.wkt = CrsWkt(crs.crs, o.wkt_version == "wkt2");
  } else {
    ctx.log().warn("the session has no georeference: deliverables are in the local map frame");
  }
  ExportCloud cloud;
  cloud.xyz = geo.ApplyAll(in.xyz);
  cloud.intensity = std::move(in.intensity);
  cloud.scan_id = std::move(in.scan_id);
  cloud.time = std::move(in.time);
  cloud.colored = col.colored;
  cloud.rgb = col.rgb;
  for (const auto& [name, map_from_lidar] : in.scan_poses) {
    cloud.scans.push_back({name, OutputFromScan(geo, map_from_lidar)});
  }
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.colored[i]) continue;
    for (int c = 0; c < 3; ++c) cloud.rgb[3 * i + c] = static_cast<uint8_t>(o.uncolored_rgb[c]);
  }

  nlohmann::json extra;
  extra["map_source"] = in.map_source;
  extra["georeference"] = {{"present", crs.georeferenced},
                           {"lat_deg", in.meta.georeference.lat_deg},
                           {"lon_deg", in.meta.georeference.lon_deg},
                           {"h_m", in.meta.georeference.h_m},
                           {"heading_deg", in.meta.georeference.heading_deg},
                           {"height", crs.georeferenced ? "WGS 84 ellipsoidal" : "map z"}};
  extra["colorization"] = {{"views", in.views.size()},
                           {"views_used", col.views_used},
                           {"visible_samples", col.visible_samples},
                           {"hidden_samples", col.hidden_samples},
                           {"isolated_points_not_occluding", col.isolated_points},
                           {"uncolored_fill_rgb", o.uncolored_rgb}};
  extra["time"] = "gps_time = session clock [s] (LAS GPS week time bit)";
  // Neighbours in sequence: LAZ predicts each point from the one before it.
  if (o.out.spatial_order) Reorder(SpatialOrder(cloud, o.out.las_scale_m), &cloud);
  DeliverableOptions dopt = o.out;
  dopt.ply_double = o.ply_position == "double";
  DeliverableTimes times;
  const nlohmann::json d = WriteDeliverables(ctx.stage_dir(), cloud, crs, dopt, extra, &times);
  for (const char* f : {"map.laz", "map.ply", "map.drc", "deliverables.json", "SHA256SUMS"}) {
    ctx.AddOutput(ctx.StagePath(f));
  }
  if (!cloud.scans.empty()) ctx.AddOutput(ctx.StagePath("scans.e57"));
  if (dopt.write_las) ctx.AddOutput(ctx.StagePath("map.las"));
  auto& m = ctx.metrics();
  m["points"] = d["points"];
  m["colored_points"] = d["colored_points"];
  m["colour_coverage"] = d["colour_coverage"];
  m["views"] = in.views.size();
  m["hidden_samples"] = col.hidden_samples;
  m["crs"] = crs.georeferenced ? crs.crs : "local";
  m["draco_bits_per_point"] = d["files"]["map.drc"]["bits_per_point"];
  m["draco_position_error_bound_m"] = d["files"]["map.drc"]["position_error_bound_m"];
  m["laz_bytes"] = d["files"]["map.laz"]["bytes"];
  m["write_s"] = {{"laz", times.laz_s},
                  {"las", times.las_s},
                  {"ply", times.ply_s},
                  {"draco", times.draco_s},
                  {"e57", times.e57_s},
                  {"sha256", times.sums_s}};
  m["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ctx.log().info("{} points, {:.1f} % coloured, CRS {}; wrote {}", cloud.size(),
                 100.0 * d["colour_coverage"].get<double>(), m["crs"].get<std::string>(),
                 ctx.stage_dir());
}

}  // namespace

const StageDef& ExportStage() {
  static const StageDef def = [] {
    StageDef d;
    d.info.name = "export";
    d.info.summary = "Colorized, georeferenced deliverables: LAZ (LAS 1.4), binary PLY, Draco, E57 scans";
    d.info.doc =
        "Colours the map (the fine map when W/fine/ has one, else the coarse map) from the "
        "ring images through the calibration with a z-buffer depth test, georeferences it to "
        "UTM when session.yaml has a georeference (else keeps the local map frame), and "
        "writes W/export/: map.laz (LASzip-compressed LAS 1.4 PDRF 7, WKT CRS; map.las too "
        "with write_las), map.ply (binary), map.drc (Draco), scans.e57 (E57, one data3D per "
        "stationary scan, fine maps only), deliverables.json (CRS, offsets, counts, bbox, "
        "colour coverage), SHA256SUMS and manifest.json. Reads W/ingest/, W/calibrate/calibration.yaml, "
        "W/coarse/trajectory.tum and map.ply, and W/fine/stations.yaml, map.ply when present. "
        "See docs/export.md.";
    d.info.version = 1;
    d.make_options = [] { return std::make_unique<ExportOptions>(); };
    d.run = Run;
    return d;
  }();
  return def;
}

}  // namespace hm::exporter
