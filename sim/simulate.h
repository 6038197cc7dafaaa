// `hybridmap simulate`: the command-line entry point (wired into pipeline/'s command table).
#pragma once

namespace hm::sim {

// argv[0] is "simulate". Returns 0 ok, 1 runtime error, 2 usage or config error.
int RunSimulate(int argc, char** argv);

}  // namespace hm::sim
