// The `intrinsics` command: reads a folder of checkerboard images, detects and refines the
// corners, calibrates (intrinsics.h) and writes the intrinsics and image geometry in our
// calibration format with the errors and the images used and rejected.
#include <CLI/CLI.hpp>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "formats/atomic_file.h"
#include "formats/yaml_util.h"
#include "stages/common/cli.h"
#include "stages/common/logging.h"
#include "stages/common/stage.h"
#include "stages/intrinsics/command_io.h"

namespace hm::intrinsics {

int RunIntrinsicsCommand(int argc, char** argv) {
  CLI::App app(
      "Target-based intrinsic calibration of the ring camera from checkerboard images "
      "(the paper's OCamCalib baseline)",
      "hybridmap intrinsics");
  std::string images, board_text, out, guess_path;
  double square_mm = 0;
  std::vector<std::string> configs, sets;
  bool verbose = false;
  app.add_option("--images", images, "Folder of board images (jpg, png, bmp, tif, pgm)")
      ->required();
  app.add_option("--board", board_text, "Inner corners COLSxROWS, e.g. 6x8")->required();
  app.add_option("--square-mm", square_mm, "Square size [mm]")
      ->required()
      ->check(CLI::PositiveNumber);
  app.add_option("--out", out, "Output calibration YAML (intrinsics, image, errors)")->required();
  app.add_option("--guess", guess_path,
                 "Calibration YAML or session.yaml: starting centre and the ring mask radii");
  app.add_option("--config", configs, "YAML config file(s) with an intrinsics section")
      ->check(CLI::ExistingFile);
  app.add_option("--set", sets, "Override one key: key=value or intrinsics.key=value");
  app.add_flag("--verbose,-v", verbose, "Debug logging");
  IntrinsicsOptions help_opts;
  std::string keys;
  try {
    keys = OptionsHelp("intrinsics", &help_opts);
  } catch (const std::exception& e) {
    keys = std::string("(cannot list config keys: ") + e.what() + ")\n";
  }
  app.footer(
      "\nWrites FILE.yaml: intrinsics and image (docs/calibration-format.md), rms_px, "
      "mean_error_px, per_image_rms_px, used, rejected (with reasons).\n\n" +
      keys + "\nExit codes: 0 ok, 1 data or runtime error, 2 usage or config error.\n");
  if (const int rc = ParseCommandLine(app, argc, argv); rc >= 0) return rc;
  BoardSpec board;
  std::smatch m;
  if (!std::regex_match(board_text, m, std::regex(R"((\d+)[xX](\d+))")) ||
      (board.cols = std::stoi(m[1])) < 2 || (board.rows = std::stoi(m[2])) < 2) {
    std::cerr << "intrinsics: --board '" << board_text
              << "': expected COLSxROWS inner corners, each >= 2 (e.g. 6x8)\n";
    return 2;
  }
  board.square_m = square_mm * 1e-3;
  IntrinsicsOptions o;
  try {
    BindOptions("intrinsics", ResolveSection("intrinsics", configs, sets), &o);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";  // already names the section and key
    return 2;
  }
  auto log = MakeStageLogger("intrinsics", "", verbose);
  try {
    formats::RingIntrinsics guess;
    formats::ImageGeometry guess_image;
    if (!guess_path.empty()) ReadGuess(guess_path, &guess, &guess_image);
    const std::vector<std::filesystem::path> files = ListImages(images);
    if (!std::filesystem::is_directory(images)) throw DataError(images + ": not a folder");
    if (files.empty()) throw DataError(images + ": no images (jpg, png, bmp, tif, pgm) found");
    std::vector<BoardView> views;
    std::vector<std::pair<std::string, std::string>> rejected;
    int rows = 0, cols = 0;
    for (size_t i = 0; i < files.size(); ++i) {
      const std::string name = files[i].filename().string();
      const cv::Mat img = cv::imread(files[i].string(), cv::IMREAD_GRAYSCALE);
      if (img.empty()) throw DataError(files[i].string() + ": cannot read the image");
      if (i == 0) rows = img.rows, cols = img.cols;
      if (img.rows != rows || img.cols != cols) {
        throw DataError(files[i].string() + ": " + std::to_string(img.cols) + "x" +
                        std::to_string(img.rows) + " px, the first image is " +
                        std::to_string(cols) + "x" + std::to_string(rows));
      }
      GrayImage g{img.rows, img.cols, std::vector<std::uint8_t>(img.datastart, img.dataend)};
      const CornerDetection d = DetectCorners(g, board, o);
      if (!d.found) {
        rejected.emplace_back(name, d.reason);
        log->info("[{}/{}] {}: {}", i + 1, files.size(), name, d.reason);
        continue;
      }
      log->info("[{}/{}] {}: {} corners, {} refined ({}), mean shift {:.3f} px", i + 1,
                files.size(), name, d.corners_uv.size(), d.refined, o.subpixel,
                d.mean_refine_shift_px);
      views.push_back({name, d.corners_uv});
    }
    if (views.empty()) {
      throw DataError(images + ": no board of " + board_text + " inner corners found in any of " +
                      std::to_string(files.size()) + " image(s) (--board counts inner corners)");
    }
    const IntrinsicsResult r =
        CalibrateIntrinsics(views, board, rows, cols, o, guess_path.empty() ? nullptr : &guess,
                            [&](const std::string& s) { log->info("{}", s); });
    if (!r.converged) throw DataError("calibration failed: " + r.why);
    const YAML::Node n = ResultYaml(r, views, board, square_mm, rows, cols,
                                    guess_path.empty() ? nullptr : &guess_image, rejected);
    formats::WriteFileAtomic(out, formats::YamlToString(n));
    log->info(
        "{} of {} images used; RMS {:.3f} px, mean per-corner error {:.3f} px, max {:.3f} "
        "px; wrote {}",
        n["used"].size(), files.size(), r.rms_px, r.mean_error_px, r.max_error_px, out);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "intrinsics: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace hm::intrinsics
