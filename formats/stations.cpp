#include "formats/stations.h"

#include <set>

#include "formats/atomic_file.h"
#include "formats/error.h"
#include "formats/yaml_util.h"

namespace hm::formats {
namespace {

// The child `key` of the map `parent` (at `where`), which must be present: a missing key is
// reported at the parent's line, where the reader has to add it.
YAML::Node Child(const YAML::Node& parent, const std::string& key, const std::string& path,
                 const std::string& where) {
  const YAML::Node n = parent[key];
  if (!n.IsDefined() || n.IsNull()) {
    throw FormatError(path, YamlLine(parent), where + "." + key + ": missing");
  }
  return n;
}

YAML::Node List(const YAML::Node& n, const std::string& path, const std::string& where) {
  if (!n.IsSequence()) throw FormatError(path, YamlLine(n), where + ": expected a list");
  return n;
}

StationStatePose ParseState(const YAML::Node& n, const std::string& path,
                            const std::string& where) {
  if (!n.IsMap()) throw FormatError(path, YamlLine(n), where + ": expected a map");
  StationStatePose s;
  s.line = YamlLine(n);
  const long long state = YamlInt(Child(n, "state", path, where), path, where + ".state");
  if (state < 0 || state > 1000000) {
    throw FormatError(path, s.line, where + ".state: " + std::to_string(state) + " out of range");
  }
  s.state = static_cast<int>(state);
  s.pitch_deg = YamlDouble(Child(n, "pitch_deg", path, where), path, where + ".pitch_deg");
  s.yaw_deg = YamlDouble(Child(n, "yaw_deg", path, where), path, where + ".yaw_deg");
  s.map_from_lidar =
      YamlRigid(Child(n, "map_from_lidar", path, where), path, where + ".map_from_lidar");
  return s;
}

std::vector<StationPoses> FromYaml(const YAML::Node& root, const std::string& path) {
  if (!root.IsMap()) throw FormatError(path, YamlLine(root), "expected a map with stations:");
  const YAML::Node list = List(Child(root, "stations", path, "(top)"), path, "stations");
  std::vector<StationPoses> out;
  std::set<std::string> ids;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string where = "stations[" + std::to_string(i) + "]";
    if (!n.IsMap()) throw FormatError(path, YamlLine(n), where + ": expected a map");
    StationPoses st;
    st.line = YamlLine(n);
    st.id = YamlString(Child(n, "id", path, where), path, where + ".id");
    if (st.id.empty()) throw FormatError(path, st.line, where + ".id: empty");
    if (!ids.insert(st.id).second) {
      throw FormatError(path, st.line, where + ".id: station " + st.id + " appears twice");
    }
    st.map_from_base =
        YamlRigid(Child(n, "map_from_base", path, where), path, where + ".map_from_base");
    const YAML::Node states = List(Child(n, "states", path, where), path, where + ".states");
    std::set<int> seen;
    for (size_t k = 0; k < states.size(); ++k) {
      const std::string w = where + ".states[" + std::to_string(k) + "]";
      st.states.push_back(ParseState(states[k], path, w));
      if (!seen.insert(st.states.back().state).second) {
        throw FormatError(path, st.states.back().line,
                          w + ".state: state " + std::to_string(st.states.back().state) +
                              " of station " + st.id + " appears twice");
      }
    }
    out.push_back(std::move(st));
  }
  return out;
}

}  // namespace

std::vector<StationPoses> ParseStations(const std::string& text, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw FormatError(path, e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
  try {
    return FromYaml(root, path);
  } catch (const YAML::Exception& e) {  // a node of an unexpected kind deep inside
    throw FormatError(path, e.mark.line + 1, e.msg);
  }
}

std::vector<StationPoses> ReadStations(const std::string& path) {
  return ParseStations(ReadFile(path), path);
}

std::string StationsToString(const std::vector<StationPoses>& stations) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (const StationPoses& s : stations) {
    YAML::Node st;
    st["id"] = s.id;
    st["map_from_base"] = RigidToYaml(s.map_from_base);
    YAML::Node states(YAML::NodeType::Sequence);
    for (const StationStatePose& x : s.states) {
      YAML::Node n;
      n["state"] = x.state;
      n["pitch_deg"] = YamlNum(x.pitch_deg);
      n["yaw_deg"] = YamlNum(x.yaw_deg);
      n["map_from_lidar"] = RigidToYaml(x.map_from_lidar);
      states.push_back(n);
    }
    st["states"] = states;
    list.push_back(st);
  }
  YAML::Node root;
  root["stations"] = list;
  return YamlToString(root);
}

void WriteStations(const std::string& path, const std::vector<StationPoses>& stations) {
  WriteFileAtomic(path, StationsToString(stations));
}

const StationPoses* FindStation(const std::vector<StationPoses>& stations, const std::string& id) {
  for (const StationPoses& s : stations) {
    if (s.id == id) return &s;
  }
  return nullptr;
}

}  // namespace hm::formats
