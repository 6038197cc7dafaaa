// The explicit command table of the `hybridmap` binary (COLMAP style): every subcommand is a
// name, a one-line summary and a Run(argc, argv) function with argv[0] = the name.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "stages/common/stage.h"

namespace hm::pipeline {

struct Command {
  std::string name;
  std::string summary;
  std::function<int(int argc, char** argv)> run;
};

// The stages of the chain, in chain order.
const std::vector<const StageDef*>& Stages();
// Every subcommand: the stages, then tools (simulate, config, version).
const std::vector<Command>& Commands();
// Entry point of the binary; testable (returns the exit code).
int Main(int argc, char** argv);

}  // namespace hm::pipeline
