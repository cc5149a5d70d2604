#include "workzone/config/fields.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace workzone {

ConfigReader::ConfigReader(YAML::Node node, std::string file, std::string prefix)
    : ConfigReader(std::move(node), std::move(file), std::move(prefix),
                   std::make_shared<std::vector<std::string>>()) {}

ConfigReader::ConfigReader(YAML::Node node, std::string file, std::string prefix,
                           std::shared_ptr<std::vector<std::string>> errors)
    : node_(std::move(node)),
      file_(std::move(file)),
      prefix_(std::move(prefix)),
      errors_(std::move(errors)) {}

std::string ConfigReader::dotted(const char* key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

YAML::Node ConfigReader::lookup(const char* key) {
  known_.insert(key);
  if (!node_ || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  YAML::Node child = node_[key];
  if (!child || child.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
  return child;
}

void ConfigReader::error(const YAML::Node& at, const char* key, const std::string& problem) {
  std::ostringstream msg;
  msg << file_;
  if (at.Mark().line >= 0) msg << ":" << at.Mark().line + 1;
  msg << ": " << dotted(key) << " " << problem;
  errors_->push_back(msg.str());
}

void ConfigReader::number(const char* key, double& value, double lo, double hi, const char*) {
  YAML::Node n = lookup(key);
  if (!n) return;
  double v = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
    error(n, key, "must be a number");
    return;
  }
  if (v < lo || v > hi) {
    std::ostringstream range;
    range << "= " << v << " is out of range [" << lo << ", " << hi << "]";
    error(n, key, range.str());
    return;
  }
  value = v;
}

void ConfigReader::integer(const char* key, int& value, int lo, int hi, const char*) {
  YAML::Node n = lookup(key);
  if (!n) return;
  int v = 0;
  if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) {
    error(n, key, "must be an integer");
    return;
  }
  if (v < lo || v > hi) {
    error(n, key,
          "= " + std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) +
              "]");
    return;
  }
  value = v;
}

void ConfigReader::flag(const char* key, bool& value, const char*) {
  YAML::Node n = lookup(key);
  if (!n) return;
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
    error(n, key, "must be true or false");
    return;
  }
  value = v;
}

void ConfigReader::text(const char* key, std::string& value, const char*) {
  YAML::Node n = lookup(key);
  if (!n) return;
  if (!n.IsScalar()) {
    error(n, key, "must be a string");
    return;
  }
  value = n.Scalar();
}

void ConfigReader::choice(const char* key, std::string& value, std::initializer_list<const char*> allowed,
                          const char*) {
  std::string v = value;
  text(key, v);
  if (v == value) return;
  if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return v == a; })) {
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    error(node_[key], key, "= '" + v + "' is not one of: " + list);
    return;
  }
  value = v;
}

void ConfigReader::text_list(const char* key, std::vector<std::string>& value, const char*) {
  YAML::Node n = lookup(key);
  if (!n) return;
  if (!n.IsSequence()) {
    error(n, key, "must be a list of strings");
    return;
  }
  std::vector<std::string> v;
  for (const auto& item : n) {
    if (!item.IsScalar()) {
      error(item, key, "must be a list of strings");
      return;
    }
    v.push_back(item.Scalar());
  }
  value = std::move(v);
}

void ConfigReader::named_lists(const char* key, NamedLists& value, const char*) {
  YAML::Node n = lookup(key);
  if (!n) return;
  if (!n.IsMap()) {
    error(n, key, "must be a mapping of name to list");
    return;
  }
  for (const auto& entry : n) {
    const std::string name = entry.first.Scalar();
    std::vector<std::string> items;
    if (entry.second.IsSequence()) {
      for (const auto& item : entry.second) {
        if (!item.IsScalar()) {
          error(item, (std::string(key) + "." + name).c_str(), "must be a list of strings");
          return;
        }
        items.push_back(item.Scalar());
      }
    } else if (!entry.second.IsNull()) {
      error(entry.second, (std::string(key) + "." + name).c_str(), "must be a list of strings");
      return;
    }
    auto it = std::find_if(value.begin(), value.end(), [&](const auto& p) { return p.first == name; });
    if (items.empty()) {
      if (it != value.end()) value.erase(it);
    } else if (it != value.end()) {
      it->second = std::move(items);
    } else {
      value.emplace_back(name, std::move(items));
    }
  }
}

void ConfigReader::named_numbers(const char* key, NamedNumbers& value, double lo, double hi, const char*) {
  YAML::Node n = lookup(key);
  if (!n) return;
  if (!n.IsMap()) {
    error(n, key, "must be a mapping of name to number");
    return;
  }
  for (const auto& entry : n) {
    const std::string name = entry.first.Scalar();
    double number = 0.0;
    if (!entry.second.IsScalar() || !YAML::convert<double>::decode(entry.second, number) ||
        !std::isfinite(number)) {
      error(entry.second, (std::string(key) + "." + name).c_str(), "must be a number");
      return;
    }
    if (number < lo || number > hi) {
      std::ostringstream range;
      range << "= " << number << " is out of range [" << lo << ", " << hi << "]";
      error(entry.second, (std::string(key) + "." + name).c_str(), range.str());
      return;
    }
    auto it = std::find_if(value.begin(), value.end(), [&](const auto& p) { return p.first == name; });
    if (it != value.end()) {
      it->second = number;
    } else {
      value.emplace_back(name, number);
    }
  }
}

void ConfigReader::check_unknown_keys() {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& entry : node_) {
    const std::string key = entry.first.Scalar();
    if (!known_.count(key)) {
      std::ostringstream msg;
      msg << file_;
      if (entry.first.Mark().line >= 0) msg << ":" << entry.first.Mark().line + 1;
      msg << ": unknown key '" << dotted(key.c_str()) << "'";
      errors_->push_back(msg.str());
    }
  }
}

Status ConfigReader::status() const {
  if (errors_->empty()) return {};
  std::string all = errors_->front();
  if (errors_->size() > 1) all += " (and " + std::to_string(errors_->size() - 1) + " more config errors)";
  return fail(all);
}

void ConfigWriter::text_list(const char* key, const std::vector<std::string>& value, const char*) {
  out_ << YAML::Key << key << YAML::Value << YAML::Flow << value;
}

void ConfigWriter::named_lists(const char* key, const NamedLists& value, const char*) {
  out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
  for (const auto& [name, items] : value) out_ << YAML::Key << name << YAML::Value << YAML::Flow << items;
  out_ << YAML::EndMap;
}

void ConfigWriter::named_numbers(const char* key, const NamedNumbers& value, double, double, const char*) {
  out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
  for (const auto& [name, number] : value) out_ << YAML::Key << name << YAML::Value << number;
  out_ << YAML::EndMap;
}

std::string ConfigReference::format_number(double v) {
  std::ostringstream out;
  out.precision(12);
  out << v;
  return out.str();
}

void ConfigReference::add(const char* key, std::string type, std::string default_value, std::string range,
                          const char* doc) {
  rows_.push_back({dotted(key), prefix_, std::move(type), std::move(default_value), std::move(range), doc});
}

void ConfigReference::number(const char* key, const double& value, double lo, double hi, const char* doc) {
  add(key, "number", std::isnan(value) ? "" : format_number(value),
      format_number(lo) + " to " + format_number(hi), doc);
}

void ConfigReference::integer(const char* key, const int& value, int lo, int hi, const char* doc) {
  add(key, "integer", std::to_string(value), std::to_string(lo) + " to " + std::to_string(hi), doc);
}

void ConfigReference::flag(const char* key, const bool& value, const char* doc) {
  add(key, "boolean", value ? "true" : "false", "true, false", doc);
}

void ConfigReference::text(const char* key, const std::string& value, const char* doc) {
  add(key, "text", value, "", doc);
}

void ConfigReference::choice(const char* key, const std::string& value,
                             std::initializer_list<const char*> allowed, const char* doc) {
  std::string range;
  for (const char* a : allowed) range += (range.empty() ? "" : ", ") + std::string(a);
  add(key, "choice", value, range, doc);
}

void ConfigReference::text_list(const char* key, const std::vector<std::string>& value, const char* doc) {
  std::string shown;
  for (const auto& item : value) shown += (shown.empty() ? "" : ", ") + item;
  add(key, "list of text", shown, "", doc);
}

void ConfigReference::named_lists(const char* key, const NamedLists& value, const char* doc) {
  std::string shown;
  for (const auto& [name, items] : value) {
    shown += (shown.empty() ? "" : "; ") + name + ": ";
    for (std::size_t i = 0; i < items.size(); ++i) shown += (i ? ", " : "") + items[i];
  }
  add(key, "mapping of name to list of text", shown, "", doc);
}

void ConfigReference::named_numbers(const char* key, const NamedNumbers& value, double lo, double hi,
                                    const char* doc) {
  std::string shown;
  for (const auto& [name, number] : value)
    shown += (shown.empty() ? "" : ", ") + name + ": " + format_number(number);
  add(key, "mapping of name to number", shown, "each " + format_number(lo) + " to " + format_number(hi), doc);
}

}  // namespace workzone
