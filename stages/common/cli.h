// The command line of every hybridmap command: one parse-and-exit rule, so that --help and
// usage errors end the same way everywhere.
#pragma once

namespace CLI {
class App;
}

namespace hm {

// Parses argv into app. Returns -1 when the command goes on; otherwise CLI11 has printed the
// help or the usage error and the return value is the exit code: 0 after --help, 2 after a
// usage error. Use: if (const int rc = ParseCommandLine(app, argc, argv); rc >= 0) return rc;
int ParseCommandLine(CLI::App& app, int argc, char** argv);

}  // namespace hm
