#include "pipeline/commands.h"

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "formats/atomic_file.h"
#include "pipeline/convert.h"
#include "pipeline/slurm_options.h"
#include "reports/batch.h"
#include "reports/report.h"
#include "sim/simulate.h"
#include "stages/calibrate/calibrate.h"
#include "stages/coarse/coarse.h"
#include "stages/common/cli.h"
#include "stages/export/export.h"
#include "stages/fine/fine.h"
#include "stages/import/import.h"
#include "stages/ingest/ingest.h"
#include "stages/intrinsics/intrinsics.h"
#include "stages/metrics/metrics.h"
#include "stages/plan/plan.h"
#include "stages/register/register.h"

namespace hm::pipeline {
namespace {

const StageDef* FindStage(const std::string& name) {
  for (const StageDef* s : Stages()) {
    if (s->info.name == name) return s;
  }
  return nullptr;
}

// `hybridmap config <stage> [--config F] [--set k=v] [--out FILE]`.
int RunConfig(int argc, char** argv) {
  CLI::App app("Print or write the resolved config of a stage (defaults + --config + --set)",
               "hybridmap config");
  std::string stage, out;
  StageInvocation inv;
  app.add_option("stage", stage, "Stage name, or slurm (the nightly batch's job resources)")
      ->required();
  app.add_option("--config", inv.config_files, "YAML config file(s) with stage sections")
      ->check(CLI::ExistingFile);
  app.add_option("--set", inv.sets, "Override one key: key=value or stage.key=value");
  app.add_option("--out", out,
                 "Write here, only when the content changed (for Make); default: print");
  app.footer("\nExit codes: 0 ok, 1 write error, 2 usage or config error.\n");
  if (const int rc = ParseCommandLine(app, argc, argv); rc >= 0) return rc;
  const StageDef* def = FindStage(stage);
  if (!def && stage == SlurmSection().info.name) def = &SlurmSection();  // not a stage
  if (!def) {
    std::cerr << "config: unknown stage '" << stage << "'\n";
    return 2;
  }
  return WriteResolvedConfig(*def, inv, out);
}

// `hybridmap report --work W` is the report stage; `hybridmap report --batch --out OUT
// [--stages "a b"] W...` writes the nightly summary.
int RunReport(int argc, char** argv) {
  CLI::App app("QA reports; --batch writes the nightly summary of many work dirs",
               "hybridmap report");
  bool batch = false;
  std::string out, stages_text;
  std::vector<std::string> works;
  bool is_batch = false;
  for (int i = 1; i < argc; ++i) is_batch = is_batch || std::string(argv[i]) == "--batch";
  if (!is_batch) return RunStage(reports::ReportStage(), argc, argv);
  app.add_flag("--batch", batch, "Summarize many session work dirs (the nightly summary)");
  app.add_option("--out", out, "Batch: folder for status.json and index.html");
  app.add_option("--stages", stages_text,
                 "Batch: the chain's stages in order, space separated (default: all stages)");
  app.add_option("work_dirs", works, "Batch: session work dirs");
  app.footer(
      "\nWrites OUT/status.json (per session: stage reached, pass/fail, error) and "
      "OUT/index.html.\nExit codes: 0 all sessions passed, 1 a session failed or a write "
      "error, 2 usage error.\n");
  if (const int rc = ParseCommandLine(app, argc, argv); rc >= 0) return rc;
  if (out.empty()) {
    std::cerr << "report: --batch needs --out\n";
    return 2;
  }
  std::vector<std::string> stages;
  std::istringstream in(stages_text);
  for (std::string s; in >> s;) stages.push_back(s);
  if (stages.empty()) {
    for (const StageDef* s : Stages()) stages.push_back(s->info.name);
  }
  std::vector<reports::SessionStatus> rows;
  for (const auto& w : works) rows.push_back(reports::ReadSessionStatus(w, stages));
  nlohmann::json j = reports::BatchStatusJson(rows);
  try {
    formats::WriteFileAtomic(out + "/status.json", j.dump(2) + "\n");
    formats::WriteFileAtomic(out + "/index.html",
                             reports::BatchPageHtml(rows, "hybridmap nightly summary"));
  } catch (const std::exception& e) {
    std::cerr << "report: " << e.what() << "\n";
    return 1;
  }
  std::cout << "report: " << rows.size() << " session(s), " << j["failed"].get<int>()
            << " failed; summary " << out << "/index.html\n";
  return j["failed"].get<int>() == 0 ? 0 : 1;
}

int RunVersion(int, char**) {
  std::cout << SoftwareVersion() << "\n";
  return 0;
}

void PrintUsage(std::ostream& os) {
  os << "hybridmap: coarse-to-fine hybrid 3D mapping, batch survey production\n\n"
     << "Usage: hybridmap <command> [options]   (hybridmap <command> --help for details)\n\n"
     << "Stages (in chain order):\n";
  for (const StageDef* s : Stages()) {
    os << "  " << s->info.name << std::string(12 - std::min<size_t>(11, s->info.name.size()), ' ')
       << s->info.summary << "\n";
  }
  os << "\nTools:\n";
  for (const Command& c : Commands()) {
    if (FindStage(c.name)) continue;
    os << "  " << c.name << std::string(12 - std::min<size_t>(11, c.name.size()), ' ') << c.summary
       << "\n";
  }
  os << "\nStage commands take --work W [--config FILE] [--set key=value]...; see README.md.\n"
     << "Exit codes: 0 ok, 1 data or runtime error, 2 usage or config error.\n";
}

}  // namespace

const std::vector<const StageDef*>& Stages() {
  static const std::vector<const StageDef*> kStages = {
      &ingest::IngestStage(),   &calibrate::CalibrateStage(), &coarse::CoarseStage(),
      &plan::PlanStage(),       &fine::FineStage(),           &reg::RegisterStage(),
      &metrics::MetricsStage(), &exporter::ExportStage(),     &reports::ReportStage()};
  return kStages;
}

const std::vector<Command>& Commands() {
  static const std::vector<Command> kCommands = [] {
    std::vector<Command> v;
    for (const StageDef* s : Stages()) {
      if (s == &reports::ReportStage()) {
        v.push_back({s->info.name, s->info.summary, RunReport});  // stage, or --batch
        continue;
      }
      v.push_back({s->info.name, s->info.summary,
                   [s](int argc, char** argv) { return RunStage(*s, argc, argv); }});
    }
    v.push_back(
        {"simulate", "Make a complete session with ground truth (truth/)", sim::RunSimulate});
    v.push_back({"convert", "Convert a point cloud by extension (E57, PTX, LAS, PLY, PCD, Draco)",
                 RunConvert});
    v.push_back({"import", "Turn ROS bags (mobile run, one per station) into a session folder",
                 importer::RunImport});
    v.push_back({"intrinsics", "Calibrate the camera's intrinsics from checkerboard images",
                 intrinsics::RunIntrinsicsCommand});
    v.push_back({"config", "Print or write the resolved config of a stage", RunConfig});
    v.push_back({"version", "Print the software version", RunVersion});
    return v;
  }();
  return kCommands;
}

int Main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(std::cerr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    PrintUsage(std::cout);
    return 0;
  }
  if (cmd == "--version") return RunVersion(0, nullptr);
  for (const Command& c : Commands()) {
    if (c.name == cmd) {
      try {
        return c.run(argc - 1, argv + 1);
      } catch (const std::exception& e) {
        std::cerr << cmd << ": " << e.what() << "\n";
        return 1;
      }
    }
  }
  std::cerr << "hybridmap: unknown command '" << cmd << "'\n\n";
  PrintUsage(std::cerr);
  return 2;
}

}  // namespace hm::pipeline
