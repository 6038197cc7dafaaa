#include "pipeline/commands.h"

#include <CLI/CLI.hpp>
#include <iostream>

#include "stages/coarse/coarse.h"
#include "stages/ingest/ingest.h"
#if HM_HAVE_SIM
#include "sim/simulate.h"
#endif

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
  app.add_option("stage", stage, "Stage name")->required();
  app.add_option("--config", inv.config_files, "YAML config file(s) with stage sections")
      ->check(CLI::ExistingFile);
  app.add_option("--set", inv.sets, "Override one key: key=value or stage.key=value");
  app.add_option("--out", out,
                 "Write here, only when the content changed (for Make); default: print");
  app.footer("\nExit codes: 0 ok, 1 write error, 2 usage or config error.\n");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  const StageDef* def = FindStage(stage);
  if (!def) {
    std::cerr << "config: unknown stage '" << stage << "'\n";
    return 2;
  }
  return WriteResolvedConfig(*def, inv, out);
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
  static const std::vector<const StageDef*> kStages = {&ingest::IngestStage(),
                                                          &coarse::CoarseStage()};
  return kStages;
}

const std::vector<Command>& Commands() {
  static const std::vector<Command> kCommands = [] {
    std::vector<Command> v;
    for (const StageDef* s : Stages()) {
      v.push_back({s->info.name, s->info.summary,
                   [s](int argc, char** argv) { return RunStage(*s, argc, argv); }});
    }
#if HM_HAVE_SIM
    v.push_back(
        {"simulate", "Make a complete session with ground truth (truth/)", sim::RunSimulate});
#endif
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
