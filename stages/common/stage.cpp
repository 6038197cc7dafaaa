#include "stages/common/stage.h"

#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>

#include "formats/atomic_file.h"
#include "formats/error.h"
#include "formats/manifest.h"
#include "formats/sha256.h"
#include "stages/common/cli.h"

namespace hm {
namespace fs = std::filesystem;

RunContext::RunContext(std::string work_dir, std::string stage,
                       std::map<std::string, std::string> flags,
                       std::shared_ptr<spdlog::logger> log)
    : work_dir_(std::move(work_dir)), flags_(std::move(flags)), log_(std::move(log)) {
  stage_dir_ = work_dir_ + "/" + stage;
}

std::string RunContext::Flag(const std::string& name) const {
  auto it = flags_.find(name);
  return it == flags_.end() ? std::string() : it->second;
}

std::string SoftwareVersion() { return std::string("hybridmap ") + HM_VERSION; }

std::string NowIsoUtc() {
  auto now = std::chrono::system_clock::now();
  std::time_t t = std::chrono::system_clock::to_time_t(now);
  auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()) % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof(out), "%s.%03dZ", buf, int(ms.count()));
  return out;
}

double PeakRssMb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_maxrss) / 1024.0;  // Linux reports KiB
}

namespace {

struct Resolved {
  std::unique_ptr<StageOptions> options;
  std::string text;  // canonical YAML of the resolved section
};

Resolved Resolve(const StageDef& def, const StageInvocation& inv) {
  Resolved r;
  r.options = def.make_options();
  YAML::Node section = ResolveSection(def.info.name, inv.config_files, inv.sets);
  r.text = BindOptions(def.info.name, section, r.options.get());
  return r;
}

void WriteFailure(const std::string& stage_dir, const std::string& stage, const std::string& why) {
  try {
    nlohmann::json j = {
        {"stage", stage}, {"status", "failed"}, {"error", why}, {"finished_at", NowIsoUtc()}};
    formats::WriteFileAtomic(stage_dir + "/status.json", j.dump(2) + "\n");
  } catch (const std::exception&) {
    // The error itself is already on stderr; a failure to record it must not mask it.
  }
}

}  // namespace

int RunStageImpl(const StageDef& def, const StageInvocation& inv) {
  const std::string& name = def.info.name;
  if (inv.work_dir.empty()) {
    std::cerr << name << ": --work is required\n";
    return 2;
  }
  for (const StageFlag& f : def.flags) {
    auto it = inv.flags.find(f.name);
    if (f.required && (it == inv.flags.end() || it->second.empty())) {
      std::cerr << name << ": --" << f.name << " is required\n";
      return 2;
    }
  }
  if (def.preflight) {
    const std::string why = def.preflight(inv);
    if (!why.empty()) {
      std::cerr << name << ": " << why << "\n";
      return 2;
    }
  }
  Resolved cfg;
  try {
    cfg = Resolve(def, inv);
  } catch (const ConfigError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 2;
  }
  const std::string stage_dir = inv.work_dir + "/" + name;
  const std::string manifest_path = stage_dir + "/manifest.json";
  int stale_temporaries = 0;
  try {
    formats::MakeDirs(stage_dir);
    // Whatever this run does, an older manifest must not stand for it.
    fs::remove(manifest_path);
    fs::remove(stage_dir + "/status.json");
    // Half-written files of an earlier run that was killed (their process is gone).
    stale_temporaries = formats::RemoveStaleTemporaries(stage_dir);
  } catch (const std::exception& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 1;
  }
  auto log = MakeStageLogger(name, stage_dir + "/log.txt", inv.verbose);
  RunContext ctx(inv.work_dir, name, inv.flags, log);
  if (stale_temporaries > 0) {
    log->warn("removed {} temporary file(s) of an earlier run that did not finish",
              stale_temporaries);
  }
  const auto t0 = std::chrono::steady_clock::now();
  formats::Manifest m;
  m.stage = name;
  m.stage_version = def.info.version;
  m.software_version = SoftwareVersion();
  m.started_at = NowIsoUtc();
  m.config_hash = formats::Sha256Hex(cfg.text);
  try {
    formats::WriteFileAtomic(stage_dir + "/config.yaml", cfg.text);
    log->info("{} (config {})", def.info.summary, m.config_hash.substr(0, 12));
    def.run(*cfg.options, ctx);
    ctx.AddOutput(stage_dir + "/config.yaml");
    m.inputs = formats::DescribeFiles(ctx.inputs());
    m.outputs = formats::DescribeFiles(ctx.outputs());
  } catch (const ConfigError& e) {
    log->error("{}", e.what());
    WriteFailure(stage_dir, name, e.what());
    return 2;
  } catch (const std::exception& e) {
    log->error("{}", e.what());
    log->error("stage failed; no manifest written");
    WriteFailure(stage_dir, name, e.what());
    return 1;
  }
  m.metrics = ctx.metrics();
  m.finished_at = NowIsoUtc();
  m.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.peak_rss_mb = PeakRssMb();
  try {
    formats::WriteManifest(manifest_path, m);
  } catch (const std::exception& e) {
    log->error("cannot write manifest: {}", e.what());
    return 1;
  }
  log->info("done in {:.2f} s, peak RSS {:.0f} MiB -> {}", m.wall_time_s, m.peak_rss_mb,
            manifest_path);
  return 0;
}

namespace {

// Adds the flags every stage shares; returns the app's footer text with the config keys.
void AddCommonFlags(CLI::App& app, const StageDef& def, StageInvocation* inv) {
  app.add_option("--work", inv->work_dir,
                 "Work directory: reads W/<previous stages>/, writes W/" + def.info.name + "/")
      ->required();
  app.add_option("--config", inv->config_files,
                 "YAML config file(s) with stage sections, applied after configs/defaults.yaml")
      ->check(CLI::ExistingFile);
  app.add_option("--set", inv->sets,
                 "Override one key: key=value or " + def.info.name + ".key=value (repeatable)");
  app.add_flag("--verbose,-v", inv->verbose, "Debug logging");
  for (const StageFlag& f : def.flags) {
    auto* opt = app.add_option_function<std::string>(
        "--" + f.name, [inv, f](const std::string& v) { inv->flags[f.name] = v; }, f.help);
    if (f.required) opt->required();
  }
}

std::string Footer(const StageDef& def) {
  std::string s = "\n" + def.info.doc + "\n\n";
  try {
    auto opts = def.make_options();
    s += OptionsHelp(def.info.name, opts.get());
  } catch (const std::exception& e) {
    s += std::string("(cannot list config keys: ") + e.what() + ")\n";
  }
  s += "\nExit codes: 0 ok, 1 data or runtime error, 2 usage or config error.\n";
  return s;
}

}  // namespace

int RunStage(const StageDef& def, int argc, char** argv) {
  CLI::App app(def.info.summary, "hybridmap " + def.info.name);
  StageInvocation inv;
  AddCommonFlags(app, def, &inv);
  app.footer(Footer(def));
  if (const int rc = ParseCommandLine(app, argc, argv); rc >= 0) return rc;
  return RunStageImpl(def, inv);
}

int WriteResolvedConfig(const StageDef& def, const StageInvocation& inv,
                        const std::string& out_path) {
  Resolved cfg;
  try {
    cfg = Resolve(def, inv);
  } catch (const ConfigError& e) {
    std::cerr << def.info.name << ": " << e.what() << "\n";
    return 2;
  }
  if (out_path.empty()) {
    std::cout << cfg.text;
    return 0;
  }
  try {
    if (fs::exists(out_path) && formats::ReadFile(out_path) == cfg.text) return 0;
    formats::WriteFileAtomic(out_path, cfg.text);
  } catch (const std::exception& e) {
    std::cerr << def.info.name << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace hm
