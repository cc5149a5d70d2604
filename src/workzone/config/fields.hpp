#pragma once
// One description of each config struct's fields serves loading (with validation), dumping the effective
// values and the generated reference (docs/config.md): a stage writes
// `template <class V> void visit_fields(V& v, XConfig& c)` once, each field with its key, range and a
// one-line description (the last argument of every visitor call).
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

  // `doc` (every visitor's last argument) is the key's one-line description; only ConfigReference uses it.
  void number(const char* key, double& value, double lo, double hi, const char* doc = "");
  void integer(const char* key, int& value, int lo, int hi, const char* doc = "");
  void flag(const char* key, bool& value, const char* doc = "");
  void text(const char* key, std::string& value, const char* doc = "");
  void choice(const char* key, std::string& value, std::initializer_list<const char*> allowed,
              const char* doc = "");
  void text_list(const char* key, std::vector<std::string>& value, const char* doc = "");
  /// A mapping of name -> list of strings. Listed names replace or add entries; an empty list removes one.
  void named_lists(const char* key, NamedLists& value, const char* doc = "");
  /// A mapping of name -> number in [lo, hi]. Listed names replace or add entries.
  void named_numbers(const char* key, NamedNumbers& value, double lo, double hi, const char* doc = "");

  template <typename Fn>
  void section(const char* key, Fn&& fn, const char* /*doc*/ = "") {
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
  void number(const char* key, const double& value, double, double, const char* = "") {
    out_ << YAML::Key << key << YAML::Value << value;
  }
  void integer(const char* key, const int& value, int, int, const char* = "") {
    out_ << YAML::Key << key << YAML::Value << value;
  }
  void flag(const char* key, const bool& value, const char* = "") {
    out_ << YAML::Key << key << YAML::Value << value;
  }
  void text(const char* key, const std::string& value, const char* = "") {
    out_ << YAML::Key << key << YAML::Value << value;
  }
  void choice(const char* key, const std::string& value, std::initializer_list<const char*>,
              const char* = "") {
    text(key, value);
  }
  void text_list(const char* key, const std::vector<std::string>& value, const char* = "");
  void named_lists(const char* key, const NamedLists& value, const char* = "");
  void named_numbers(const char* key, const NamedNumbers& value, double, double, const char* = "");
  template <typename Fn>
  void section(const char* key, Fn&& fn, const char* = "") {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    fn(*this);
    out_ << YAML::EndMap;
  }

 private:
  YAML::Emitter& out_;
};

/// Collects every key with its type, default, range and description, in visiting order (for `workzone
/// config --reference-markdown`, which writes docs/config.md).
class ConfigReference {
 public:
  // Lets a visit_fields describe a key whose entries are open-ended (e.g. per-context presets) once.
  static constexpr bool kDocumenting = true;
  struct Row {
    std::string key;      // dotted
    std::string section;  // dotted section it belongs to; empty at the top level
    std::string type;
    std::string default_value;
    std::string range;
    std::string doc;
  };
  struct Section {
    std::string name;  // dotted
    std::string doc;
  };

  void number(const char* key, const double& value, double lo, double hi, const char* doc = "");
  void integer(const char* key, const int& value, int lo, int hi, const char* doc = "");
  void flag(const char* key, const bool& value, const char* doc = "");
  void text(const char* key, const std::string& value, const char* doc = "");
  void choice(const char* key, const std::string& value, std::initializer_list<const char*> allowed,
              const char* doc = "");
  void text_list(const char* key, const std::vector<std::string>& value, const char* doc = "");
  void named_lists(const char* key, const NamedLists& value, const char* doc = "");
  void named_numbers(const char* key, const NamedNumbers& value, double lo, double hi, const char* doc = "");
  template <typename Fn>
  void section(const char* key, Fn&& fn, const char* doc = "") {
    const std::string outer = prefix_;
    prefix_ = dotted(key);
    sections_.push_back({prefix_, doc});
    fn(*this);
    prefix_ = outer;
  }

  const std::vector<Row>& rows() const { return rows_; }
  const std::vector<Section>& sections() const { return sections_; }
  /// A number as the reference prints it (shortest form that reads back the same to 12 digits).
  static std::string format_number(double v);

 private:
  std::string dotted(const char* key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  void add(const char* key, std::string type, std::string default_value, std::string range, const char* doc);

  std::string prefix_;
  std::vector<Row> rows_;
  std::vector<Section> sections_;
};

/// True for visitors that describe keys rather than read or write values.
template <typename V>
inline constexpr bool kDocumentingVisitor = requires {
  V::kDocumenting;
};

}  // namespace workzone
