// The calibrate stage's inputs (adapter side, with paths): the calibration capture's station, its
// gimbal-state clouds and each state's bracket as a view of the solve.
#pragma once

#include <vector>

#include "formats/session.h"
#include "formats/session_index.h"
#include "stages/calibrate/calibrate.h"
#include "stages/calibrate/core.h"
#include "stages/common/stage.h"

namespace hm::calibrate {

// The station named by session.yaml's calibration: entry (`file` names session.yaml in errors).
const formats::IndexedStation& CaptureStation(const formats::SessionIndex& index,
                                              const formats::SessionMeta& meta,
                                              const std::string& file);

// Every gimbal state's cloud of the station with its gimbal prior; *reference = the index of
// the calibration state.
std::vector<StateCloud> ReadStates(const formats::IndexedStation& st, const formats::SessionMeta& m,
                                   RunContext& ctx, int* reference);

// One gimbal state's images as a view of the solve: the fused bracket and its edges.
struct CameraView {
  int state = 0;
  int bracket = 0;  // images fused (0: the state has none)
  Image8 fused, edge_image;
  EdgeSet edges;
  double fusion_s = 0;
};
CameraView ReadCameraView(const formats::IndexedStation& st, int state,
                          const formats::SessionMeta& meta, const CalibrateOptions& opt,
                          const CameraEdgeOptions& ceo, RunContext& ctx);

}  // namespace hm::calibrate
