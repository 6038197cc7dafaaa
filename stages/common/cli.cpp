#include "stages/common/cli.h"

#include <CLI/CLI.hpp>

namespace hm {

int ParseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help is a ParseError whose exit code is 0; every other one is a usage error.
    return app.exit(e) == 0 ? 0 : 2;
  }
  return -1;
}

}  // namespace hm
