#include "stages/common/options.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "formats/error.h"
#include "formats/yaml_util.h"

namespace hm {
namespace {

std::string ScalarText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

std::string NumberText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

OptionBinder::OptionBinder(YAML::Node section, std::string where)
    : section_(std::move(section)), where_(std::move(where)) {}

void OptionBinder::Fail(const std::string& key, const std::string& what) const {
  throw ConfigError(where_ + ": config key '" + key + "': " + what);
}

YAML::Node OptionBinder::Take(const std::string& key, const std::string& type) {
  if (std::find(bound_.begin(), bound_.end(), key) != bound_.end()) {
    throw std::logic_error(where_ + ": option '" + key + "' bound twice");
  }
  bound_.push_back(key);
  YAML::Node n = section_.IsMap() ? section_[key] : YAML::Node();
  if (!n.IsDefined() || n.IsNull()) {
    Fail(key, "missing (every key needs a value in configs/defaults.yaml)");
  }
  if (type != "list" && !n.IsScalar()) Fail(key, "expected a " + type + ", found a list or map");
  return n;
}

void OptionBinder::Double(const std::string& key, double* field, const std::string& unit,
                          const std::string& doc, double min, double max) {
  YAML::Node n = Take(key, "double");
  double v;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    Fail(key, "expected a number, found '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) Fail(key, "must be finite");
  std::string range = "[" + NumberText(min) + ", " + NumberText(max) + "]";
  if (v < min || v > max) Fail(key, "value " + n.Scalar() + " out of range " + range);
  *field = v;
  specs_.push_back({key, "double", unit, doc, n.Scalar(), range});
  resolved_[key] = formats::YamlNum(v);
}

void OptionBinder::Int(const std::string& key, int* field, const std::string& unit,
                       const std::string& doc, int min, int max) {
  YAML::Node n = Take(key, "int");
  long long v;
  try {
    v = n.as<long long>();
  } catch (const YAML::Exception&) {
    Fail(key, "expected an integer, found '" + n.Scalar() + "'");
  }
  std::string range = "[" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (v < min || v > max) Fail(key, "value " + n.Scalar() + " out of range " + range);
  *field = int(v);
  specs_.push_back({key, "int", unit, doc, n.Scalar(), range});
  resolved_[key] = *field;
}

void OptionBinder::Bool(const std::string& key, bool* field, const std::string& doc) {
  YAML::Node n = Take(key, "bool");
  const std::string& s = n.Scalar();
  if (s == "true")
    *field = true;
  else if (s == "false")
    *field = false;
  else
    Fail(key, "expected true or false, found '" + s + "'");
  specs_.push_back({key, "bool", "", doc, s, "true|false"});
  resolved_[key] = *field;
}

void OptionBinder::String(const std::string& key, std::string* field, const std::string& doc,
                          const std::vector<std::string>& choices) {
  YAML::Node n = Take(key, "string");
  std::string v = n.Scalar();
  std::string range;
  for (const auto& c : choices) range += (range.empty() ? "one of " : "|") + c;
  if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end()) {
    Fail(key, "'" + v + "' is not " + range);
  }
  *field = v;
  specs_.push_back({key, "string", "", doc, v, range});
  resolved_[key] = v;
}

void OptionBinder::Doubles(const std::string& key, std::vector<double>* field,
                           const std::string& unit, const std::string& doc, size_t min_len,
                           size_t max_len, double min, double max) {
  YAML::Node n = Take(key, "list");
  if (!n.IsSequence()) Fail(key, "expected a list of numbers like [1, 2]");
  if (n.size() < min_len || n.size() > max_len) {
    Fail(key, "expected " + std::to_string(min_len) + ".." +
                  (max_len == std::numeric_limits<size_t>::max() ? std::string("n")
                                                                 : std::to_string(max_len)) +
                  " numbers, found " + std::to_string(n.size()));
  }
  std::vector<double> out;
  for (size_t i = 0; i < n.size(); ++i) {
    double v;
    try {
      v = n[i].as<double>();
    } catch (const YAML::Exception&) {
      Fail(key, "element " + std::to_string(i) + " is not a number");
    }
    if (!std::isfinite(v) || v < min || v > max) {
      Fail(key, "element " + std::to_string(i) + " out of range [" + NumberText(min) + ", " +
                    NumberText(max) + "]");
    }
    out.push_back(v);
  }
  *field = out;
  YAML::Node r(YAML::NodeType::Sequence);
  for (double v : out) r.push_back(formats::YamlNum(v));
  r.SetStyle(YAML::EmitterStyle::Flow);
  specs_.push_back({key, "list", unit, doc, ScalarText(n),
                    "each in [" + NumberText(min) + ", " + NumberText(max) + "]"});
  resolved_[key] = r;
}

void OptionBinder::RejectUnknown() const {
  if (!section_.IsMap()) return;
  std::string unknown;
  for (auto it = section_.begin(); it != section_.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (std::find(bound_.begin(), bound_.end(), k) == bound_.end()) {
      unknown += (unknown.empty() ? "'" : ", '") + k + "'";
    }
  }
  if (!unknown.empty()) throw ConfigError(where_ + ": unknown config key(s) " + unknown);
}

YAML::Node DefaultSection(const std::string& section_name) {
  const auto& files = EmbeddedConfigs();
  auto it = files.find("defaults.yaml");
  if (it == files.end()) throw ConfigError("configs/defaults.yaml is not embedded");
  YAML::Node all = YAML::Load(it->second);
  YAML::Node s = all[section_name];
  if (!s.IsDefined() || !s.IsMap()) {
    throw ConfigError("configs/defaults.yaml has no section '" + section_name + "'");
  }
  return YAML::Clone(s);
}

namespace {
void Overlay(YAML::Node* dst, const YAML::Node& src, const std::string& where) {
  if (!src.IsMap()) throw ConfigError(where + ": section must be a map of key: value");
  for (auto it = src.begin(); it != src.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (!(*dst)[k].IsDefined()) throw ConfigError(where + ": unknown config key '" + k + "'");
    (*dst)[k] = YAML::Clone(it->second);
  }
}
}  // namespace

YAML::Node ResolveSection(const std::string& section_name,
                          const std::vector<std::string>& config_files,
                          const std::vector<std::string>& sets) {
  YAML::Node section = DefaultSection(section_name);
  YAML::Node all_defaults = YAML::Load(EmbeddedConfigs().at("defaults.yaml"));
  for (const std::string& path : config_files) {
    YAML::Node file;
    try {
      file = formats::LoadYamlFile(path);
    } catch (const formats::FormatError& e) {
      throw ConfigError(e.what());
    }
    if (file.IsNull()) continue;
    if (!file.IsMap()) throw ConfigError(path + ": a config file is a map of stage sections");
    for (auto it = file.begin(); it != file.end(); ++it) {
      const std::string s = it->first.Scalar();
      if (!all_defaults[s].IsDefined()) {
        throw ConfigError(path + ":" + std::to_string(formats::YamlLine(it->first)) +
                          ": unknown section '" + s + "'");
      }
      if (s == section_name) Overlay(&section, it->second, path + ": " + s);
    }
  }
  for (const std::string& kv : sets) {
    size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw ConfigError("--set '" + kv + "': expected key=value");
    }
    std::string key = kv.substr(0, eq);
    const std::string value = kv.substr(eq + 1);
    size_t dot = key.find('.');
    if (dot != std::string::npos) {
      const std::string s = key.substr(0, dot);
      if (!all_defaults[s].IsDefined())
        throw ConfigError("--set '" + kv + "': unknown section '" + s + "'");
      if (s != section_name) continue;  // meant for another stage
      key = key.substr(dot + 1);
    }
    if (!section[key].IsDefined()) {
      throw ConfigError("--set '" + kv + "': unknown config key '" + key + "' for " + section_name);
    }
    YAML::Node v;
    try {
      v = YAML::Load(value);
    } catch (const YAML::Exception& e) {
      throw ConfigError("--set '" + kv + "': cannot parse value: " + e.msg);
    }
    section[key] = v;
  }
  return section;
}

std::string BindOptions(const std::string& section_name, const YAML::Node& section,
                        StageOptions* opts, std::vector<OptionSpec>* specs) {
  OptionBinder b(section, section_name);
  opts->Bind(b);
  b.RejectUnknown();
  std::string why;
  if (!opts->Check(&why)) throw ConfigError(section_name + ": invalid options: " + why);
  if (specs) *specs = b.specs();
  YAML::Node out;
  out[section_name] = b.resolved();
  return formats::YamlToString(out);
}

std::string OptionsHelp(const std::string& section_name, StageOptions* opts) {
  std::vector<OptionSpec> specs;
  OptionBinder b(DefaultSection(section_name), section_name);
  opts->Bind(b);
  std::ostringstream s;
  s << "Config keys (section '" << section_name << "' of configs/defaults.yaml; override with "
    << "--config FILE or --set key=value):\n";
  for (const auto& sp : b.specs()) {
    s << "  " << sp.key << "  (" << sp.type << (sp.unit.empty() ? "" : ", " + sp.unit) << ")  "
      << sp.doc << "  [default: " << sp.default_text << "]";
    if (!sp.range_text.empty()) s << " " << sp.range_text;
    s << "\n";
  }
  return s.str();
}

}  // namespace hm
