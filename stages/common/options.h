// Stage options: flat structs bound to a YAML section by key, with type, unit, range and doc.
// configs/defaults.yaml is the only place defaults live (embedded into the binary at build
// time); option structs carry no default values of their own. Unknown keys and out-of-range
// values are errors that name the key.
#pragma once

#include <yaml-cpp/yaml.h>

#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace hm {

// A bad config file, --set or option value: exit code 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What --help shows for one key.
struct OptionSpec {
  std::string key;
  std::string type;  // double, int, bool, string, list
  std::string unit;  // "m", "s", "deg", "px", "" for unitless
  std::string doc;
  std::string default_text;  // from configs/defaults.yaml
  std::string range_text;    // "[0, 10]", "one of a|b", ...
};

class OptionBinder {
 public:
  // `section` is the resolved YAML map of one stage; `where` prefixes messages ("ingest").
  OptionBinder(YAML::Node section, std::string where);

  void Double(const std::string& key, double* field, const std::string& unit,
              const std::string& doc, double min = -std::numeric_limits<double>::infinity(),
              double max = std::numeric_limits<double>::infinity());
  void Int(const std::string& key, int* field, const std::string& unit, const std::string& doc,
           int min = std::numeric_limits<int>::min(), int max = std::numeric_limits<int>::max());
  void Bool(const std::string& key, bool* field, const std::string& doc);
  void String(const std::string& key, std::string* field, const std::string& doc,
              const std::vector<std::string>& choices = {});
  void Doubles(const std::string& key, std::vector<double>* field, const std::string& unit,
               const std::string& doc, size_t min_len = 0,
               size_t max_len = std::numeric_limits<size_t>::max(),
               double min = -std::numeric_limits<double>::infinity(),
               double max = std::numeric_limits<double>::infinity());

  // Throws ConfigError naming every key of the section that no Bind call consumed.
  void RejectUnknown() const;
  const std::vector<OptionSpec>& specs() const { return specs_; }
  // The bound values in bind order (what W/<stage>/config.yaml holds).
  const YAML::Node& resolved() const { return resolved_; }

 private:
  YAML::Node Take(const std::string& key, const std::string& type);
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;

  YAML::Node section_;
  std::string where_;
  std::vector<std::string> bound_;
  std::vector<OptionSpec> specs_;
  YAML::Node resolved_;
};

// Base of every stage's options: Bind() declares every key, Check() validates relations
// between them (Ceres style) and says why in *why.
class StageOptions {
 public:
  virtual ~StageOptions() = default;
  virtual void Bind(OptionBinder& b) = 0;
  virtual bool Check(std::string* why) const {
    (void)why;
    return true;
  }
};

// The embedded configs/ files by name ("defaults.yaml", "presets/tiny.yaml", ...).
const std::map<std::string, std::string>& EmbeddedConfigs();
// The section of defaults.yaml for `section_name`; throws ConfigError when absent.
YAML::Node DefaultSection(const std::string& section_name);

// Merges, in order: defaults.yaml[section], the same section of each --config file (top-level
// keys must be known sections), then each --set "key=value" or "section.key=value" (the value
// is parsed as YAML, so lists are "[1, 2]"). Throws ConfigError naming the file or the key.
YAML::Node ResolveSection(const std::string& section_name,
                          const std::vector<std::string>& config_files,
                          const std::vector<std::string>& sets);

// Binds `opts` to a resolved section, rejects unknown keys, runs Check(). Returns the
// canonical resolved YAML text. Throws ConfigError.
std::string BindOptions(const std::string& section_name, const YAML::Node& section,
                        StageOptions* opts, std::vector<OptionSpec>* specs = nullptr);

// Convenience for tests and library users: the defaults plus `sets`, bound and checked.
template <typename Options>
Options DefaultOptions(const std::string& section_name, const std::vector<std::string>& sets = {}) {
  Options o;
  BindOptions(section_name, ResolveSection(section_name, {}, sets), &o);
  return o;
}

// Help text for every key of an options struct: "  key  (type, unit) doc [default: x] range".
std::string OptionsHelp(const std::string& section_name, StageOptions* opts);

}  // namespace hm
