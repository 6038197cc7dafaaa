// The intrinsics command's file side (command_io.cpp); not used by the algorithms.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "stages/intrinsics/intrinsics.h"

namespace hm::intrinsics {

// Every *.jpg|jpeg|png|bmp|tif|tiff|pgm|ppm file of dir, sorted; empty when dir is not a folder.
std::vector<std::filesystem::path> ListImages(const std::string& dir);

// --guess: a calibration YAML (intrinsics, image) or a session.yaml (camera). Throws
// FormatError / DataError naming the file.
void ReadGuess(const std::string& path, formats::RingIntrinsics* k, formats::ImageGeometry* g);

// FILE.yaml: intrinsics and image in the calibration format (ring radii from guess_image, or
// the span the corners covered when null), the errors, the board, used and rejected images
// (rejected_before: the images without a board, listed first).
YAML::Node ResultYaml(const IntrinsicsResult& r, const std::vector<BoardView>& views,
                      const BoardSpec& board, double square_mm, int rows, int cols,
                      const formats::ImageGeometry* guess_image,
                      const std::vector<std::pair<std::string, std::string>>& rejected_before);

}  // namespace hm::intrinsics
