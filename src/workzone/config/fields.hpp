#pragma once
// One description of each config struct's fields serves both loading (with validation) and dumping
// the documented defaults: a stage writes `template <class V> void visit_fields(V& v, XConfig& c)` once.
#include <initializer_list>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "workzone/core/result.hpp"

namespace workzone {

using NamedLists = std::vector<std::pair<std::string, std::vector<std::string>>>;
using NamedNumbers = std::vector<std::pair<std::string, double>>;

/// Reads one YAML mapping into config fields. Unknown keys, wrong types and out-of-range values become
/// errors that name the file, the line and the dotted key; the first error is reported by `status()`.
class ConfigReader {
 public:
  ConfigReader(YAML::Node node, std::string file, std::string prefix = {});

  void number(const char* key, double& value, double lo, double hi);
  void integer(const char* key, int& value, int lo, int hi);
  void flag(const char* key, bool& value);
  void text(const char* key, std::string& value);
  void choice(const char* key, std::string& value, std::initializer_list<const char*> allowed);
  void text_list(const char* key, std::vector<std::string>& value);
  /// A mapping of name -> list of strings. Listed names replace or add entries; an empty list removes one.
  void named_lists(const char* key, NamedLists& value);
  /// A mapping of name -> number in [lo, hi]. Listed names replace or add entries.
  void named_numbers(const char* key, NamedNumbers& value, double lo, double hi);

  template <typename Fn>
  void section(const char* key, Fn&& fn) {
    YAML::Node child = lookup(key);
    if (!child) return;
    if (!child.IsMap()) {
      error(child, key, "must be a mapping");
      return;
    }
    ConfigReader nested(child, file_, dotted(key), errors_);
    fn(nested);
    nested.check_unknown_keys();
  }

  /// Reports keys present in the mapping that no field read. Call once after all fields were visited.
  void check_unknown_keys();
  Status status() const;

 private:
  ConfigReader(YAML::Node node, std::string file, std::string prefix,
               std::shared_ptr<std::vector<std::string>> errors);
  YAML::Node lookup(const char* key);
  std::string dotted(const char* key) const;
  void error(const YAML::Node& at, const char* key, const std::string& problem);

  YAML::Node node_;
  std::string file_;
  std::string prefix_;
  std::set<std::string> known_;
  std::shared_ptr<std::vector<std::string>> errors_;
};

/// Emits the same fields as YAML (used by `workzone config` to print the effective configuration).
class ConfigWriter {
 public:
  explicit ConfigWriter(YAML::Emitter& out) : out_(out) {}
  void number(const char* key, const double& value, double, double) {
    out_ << YAML::Key << key << YAML::Value << value;
  }
  void integer(const char* key, const int& value, int, int) {
    out_ << YAML::Key << key << YAML::Value << value;
  }
  void flag(const char* key, const bool& value) { out_ << YAML::Key << key << YAML::Value << value; }
  void text(const char* key, const std::string& value) { out_ << YAML::Key << key << YAML::Value << value; }
  void choice(const char* key, const std::string& value, std::initializer_list<const char*>) {
    text(key, value);
  }
  void text_list(const char* key, const std::vector<std::string>& value);
  void named_lists(const char* key, const NamedLists& value);
  void named_numbers(const char* key, const NamedNumbers& value, double, double);
  template <typename Fn>
  void section(const char* key, Fn&& fn) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    fn(*this);
    out_ << YAML::EndMap;
  }

 private:
  YAML::Emitter& out_;
};

}  // namespace workzone
