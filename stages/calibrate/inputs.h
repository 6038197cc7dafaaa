// The calibrate stage's inputs (adapter side, with paths): the calibration capture's station, its
// gimbal-state clouds and each state's bracket as a view of the solve.
#pragma once

#include <vector>

#include "formats/session.h"
#include "formats/session_index.h"
#include "stages/calibrate/calibrate.h"
#include "stages/calibrate/core.h"
#include "stages/calibrate/coverage.h"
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
  int bracket = 0;    // images fused (0: the state has none)
  bool grey = false;  // fused as one channel (IsGreyFrame of every image)
  int bits = 8;       // of the bracket's samples
  Image8 fused, edge_image;
  EdgeSet edges;
  CannyThresholds canny;  // what Canny ran with
  double fusion_s = 0;
};
CameraView ReadCameraView(const formats::IndexedStation& st, int state,
                          const formats::SessionMeta& meta, const CalibrateOptions& opt,
                          RunContext& ctx);

// The other gimbal states' images (all but `reference`), each a view with at least
// min_camera_edges edge pixels (fewer: logged and left out); `state` indexes the stitched states.
std::vector<CameraView> MoreViews(const formats::IndexedStation& st, int reference,
                                  const formats::SessionMeta& meta, const CalibrateOptions& opt,
                                  RunContext& ctx);
// The initial guess: session.yaml's rig (`file` names it), r(θ) padded to poly_degree + 1
// coefficients; DataError when it has more.
formats::Calibration InitialGuess(const formats::SessionMeta& meta, int poly_degree,
                                  const std::string& file);

// With truth/stations.yaml: each stitched state's rotation error against the true relative
// pose [deg] (NaN without the file or the state) (truth.cpp).
std::vector<double> StitchTruthDeg(const formats::SessionIndex& index,
                                   const formats::IndexedStation& st, int reference,
                                   const StitchResult& stitched, RunContext& ctx);
// With truth/calibration.yaml: the result's and the guess's errors into the manifest's metrics.
void TruthMetrics(const formats::SessionIndex& index, const formats::Calibration& cal,
                  const formats::Calibration& initial, const RingCoverage& coverage,
                  RunContext& ctx);

}  // namespace hm::calibrate
