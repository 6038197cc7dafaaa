// Clouds written by other tools name their per-point fields differently from the session
// contract (x y z intensity t, t in seconds since the cloud's stamp). One documented rule maps
// them (docs/session-format.md, "Clouds from other tools"); nothing is guessed silently: the
// caller logs the returned description.
#pragma once

#include <string>

#include "formats/point_cloud.h"

namespace hm::formats {

// In place, only for fields the cloud lacks:
// - intensity ← reflectivity (same 0..255 scale);
// - t [s since stamp_s] ← the first present of offset_time (ns since the stamp), timestamp
//   (ns, absolute on the session clock: t = timestamp·1e-9 − stamp_s), time (s since the
//   stamp), curvature (FAST-LIO: ms since the stamp).
// Returns what was mapped ("reflectivity -> intensity, timestamp [ns, absolute] -> t"), "" when
// the cloud already had both fields or has no source for them.
std::string MapForeignFields(PointCloud* cloud, double stamp_s);

}  // namespace hm::formats
