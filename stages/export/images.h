// Image preparation for colourization: reading 8-bit colour images, and exposure fusion of a
// bracket (Mertens et al., "Exposure Fusion", 2007, through OpenCV's MergeMertens), which
// needs no camera response curve and keeps detail both in the dark and the bright parts of a
// station's view. OpenCV stays in images.cpp.
#pragma once

#include <string>
#include <vector>

#include "stages/export/colorize.h"

namespace hm::exporter {

// Reads an image as 8-bit RGB (grey images are expanded). Throws std::runtime_error naming
// the file when it cannot be read.
RgbImage ReadRgbImage(const std::string& path);

// Fuses images of one view taken at different exposures (same size). One image is returned
// as is. Throws std::invalid_argument for an empty set or differing sizes.
RgbImage FuseExposures(const std::vector<RgbImage>& bracket);

}  // namespace hm::exporter
