// The stage framework: a stage is a name, a one-line summary, a doc, an options struct and a
// run function over a RunContext. RunStage() does everything around it that every stage must
// do the same way: CLI, config resolution, W/<stage>/config.yaml, logging, timing, peak RSS,
// manifest.json (written last, atomically), exit codes (0 ok, 1 data/runtime, 2 usage/config).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "stages/common/logging.h"
#include "stages/common/options.h"

namespace hm {

// Bad data or a failed computation: exit code 1. Prefix with the file/field where one applies.
class DataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StageInfo {
  std::string name;     // subcommand and W/<name>/ folder
  std::string summary;  // one line for `hybridmap --help`
  std::string doc;      // paragraph for `hybridmap <name> --help`
  int version = 1;      // bump when outputs change meaning
};

// A stage-specific command-line flag (e.g. ingest's --session), passed as a string.
struct StageFlag {
  std::string name;  // without dashes
  std::string help;
  bool required = false;
};

class RunContext {
 public:
  RunContext(std::string work_dir, std::string stage, std::map<std::string, std::string> flags,
             std::shared_ptr<spdlog::logger> log);

  const std::string& work_dir() const { return work_dir_; }
  const std::string& stage_dir() const { return stage_dir_; }
  // W/<stage>/<rel> and W/<rel>.
  std::string StagePath(const std::string& rel) const { return stage_dir_ + "/" + rel; }
  std::string WorkPath(const std::string& rel) const { return work_dir_ + "/" + rel; }
  // Value of a stage flag ("" when not given).
  std::string Flag(const std::string& name) const;

  spdlog::logger& log() { return *log_; }
  // Files hashed into the manifest (inputs read, outputs written).
  void AddInput(const std::string& path) { inputs_.push_back(path); }
  void AddOutput(const std::string& path) { outputs_.push_back(path); }
  const std::vector<std::string>& inputs() const { return inputs_; }
  const std::vector<std::string>& outputs() const { return outputs_; }
  // Figures for the manifest's metrics map.
  nlohmann::json& metrics() { return metrics_; }

 private:
  std::string work_dir_, stage_dir_;
  std::map<std::string, std::string> flags_;
  std::shared_ptr<spdlog::logger> log_;
  std::vector<std::string> inputs_, outputs_;
  nlohmann::json metrics_ = nlohmann::json::object();
};

struct StageDef {
  StageInfo info;
  std::vector<StageFlag> flags;
  std::function<std::unique_ptr<StageOptions>()> make_options;
  std::function<void(const StageOptions&, RunContext&)> run;
  // Optional check of the invocation before anything is created under W (e.g. ingest refuses a
  // work dir inside the session); returns the error text, empty when fine. Exit code 2.
  std::function<std::string(const struct StageInvocation&)> preflight;
};

// What the command line asked for (RunStageImpl is the testable part).
struct StageInvocation {
  std::string work_dir;
  std::vector<std::string> config_files;
  std::vector<std::string> sets;
  std::map<std::string, std::string> flags;
  bool verbose = false;
};

// Parses argv (argv[0] = the stage name) and runs the stage.
int RunStage(const StageDef& def, int argc, char** argv);
int RunStageImpl(const StageDef& def, const StageInvocation& inv);

// `hybridmap config <stage> ...`: writes the resolved config of a stage to `out_path` only when
// its content changed (so Make can depend on it), or prints it when out_path is empty.
int WriteResolvedConfig(const StageDef& def, const StageInvocation& inv,
                        const std::string& out_path);

// The software version string recorded in manifests.
std::string SoftwareVersion();
// Current UTC time as ISO 8601 with milliseconds.
std::string NowIsoUtc();
// Peak resident set size of this process [MiB].
double PeakRssMb();

}  // namespace hm
