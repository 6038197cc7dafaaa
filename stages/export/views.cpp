// Colouring the map from its views: each view's images read (LoadView) only when the view can
// colour a point, fed to the Colorizer (colorize.h) in order, with progress in the log.
#include "stages/export/export.h"
#include "stages/export/inputs.h"

namespace hm::exporter {

ColorizeResult ColorizeViews(const ExportInputs& in, const ExportOptions& o, spdlog::logger* log) {
  ColorizeResult col;
  col.rgb.assign(in.xyz.size() * 3, 0);
  col.colored.assign(in.xyz.size(), 0);
  if (o.colorize && in.views.empty()) {
    log->warn("no image has a pose: every point stays uncoloured (flagged)");
  }
  if (o.colorize) {
    Colorizer colorizer(in.xyz, in.time, in.cal, o.color);
    Progress progress(log, "colorize", in.views.size());
    size_t skipped = 0;
    for (const ViewSpec& v : in.views) {
      // A mobile image's window may hold no point of a fine map (its points are the stations'):
      // such a view would colour nothing, so its images are not even read.
      if (!colorizer.HasPointsInWindow(v.view)) {
        log->debug("{}: no map point captured within {} s of it, skipped", v.label,
                   o.max_time_offset_s);
        ++skipped;
        progress.Tick();
        continue;
      }
      try {
        const size_t got = colorizer.AddView(v.view, LoadView(v, o));
        log->debug("{}: {} samples", v.label, got);
      } catch (const std::exception& e) {
        throw DataError(v.label + " (" + v.paths.front() + "): " + e.what());
      }
      progress.Tick();
    }
    progress.Done();
    if (skipped > 0) {
      log->info("{} of {} views skipped: no map point was captured within {} s of them", skipped,
                in.views.size(), o.max_time_offset_s);
    }
    col = colorizer.Finish();
  } else {
    log->warn("colorize is off: every point is flagged uncoloured");
  }

  return col;
}

}  // namespace hm::exporter
