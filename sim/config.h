// The simulator's configuration: configs/simulate.yaml (embedded) → preset → --config files →
// --set, bound into SimOptions with the stage framework's OptionBinder, one sub-section at a
// time (simulate.scene, simulate.lidar, ...). Unknown keys and bad values are ConfigErrors.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "sim/sim_options.h"
#include "stages/common/options.h"

namespace hm::sim {

// The preset names (configs/presets/sim-<name>.yaml that are embedded).
std::vector<std::string> PresetNames();

// The merged `simulate:` map. Throws ConfigError naming the preset, file or key.
YAML::Node ResolveSimConfig(const std::string& preset, const std::vector<std::string>& config_files,
                            const std::vector<std::string>& sets);

// Binds every key, checks relations between them. *resolved gets the canonical values (what
// truth/sim.yaml records); *specs (optional) what --help lists.
SimOptions BindSimOptions(const YAML::Node& simulate, YAML::Node* resolved,
                          std::vector<OptionSpec>* specs = nullptr);

// Convenience for tests: preset + sets, bound; seed as given.
SimOptions PresetOptions(const std::string& preset, uint64_t seed,
                         const std::vector<std::string>& sets = {});

// configs/simulate.yaml alone (no preset) with `sets` over it, bound and checked: the
// simulator's defaults for tests and benches (the option structs carry none of their own).
SimOptions DefaultSimOptions(const std::vector<std::string>& sets = {});

}  // namespace hm::sim
