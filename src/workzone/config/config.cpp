#include "workzone/config/config.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace workzone {
namespace {

template <typename V, typename C>
void visit_config(V& v, C& c) {
  v.section("fusion", [&](auto& s) { visit_fields(s, c.temporal.fusion); });
  v.section("state_machine", [&](auto& s) { visit_fields(s, c.temporal.state_machine); });
  v.named_lists("cue_groups", c.temporal.cue_groups.groups);
  v.section("detector", [&](auto& s) { visit_fields(s, c.detector); });
  v.section("speed", [&](auto& s) { visit_fields(s, c.speed); });
}

Status check_consistency(const Config& c, const std::string& source) {
  const auto& sm = c.temporal.state_machine;
  if (sm.entry_threshold < sm.approach_threshold) {
    return fail(source + ": state_machine.entry_threshold (" + std::to_string(sm.entry_threshold) +
                ") must not be below state_machine.approach_threshold (" +
                std::to_string(sm.approach_threshold) + ")");
  }
  if (sm.exit_threshold > sm.entry_threshold) {
    return fail(source + ": state_machine.exit_threshold (" + std::to_string(sm.exit_threshold) +
                ") must not be above state_machine.entry_threshold (" + std::to_string(sm.entry_threshold) +
                ")");
  }
  return {};
}

}  // namespace

Result<Config> parse_config(const std::string& yaml_text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return fail(source_name + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  Config config;
  if (!root || root.IsNull()) return config;
  if (!root.IsMap()) return fail(source_name + ": the top level must be a mapping of sections");
  ConfigReader reader(root, source_name);
  visit_config(reader, config);
  reader.check_unknown_keys();
  if (auto st = reader.status(); !st) return tl::unexpected(st.error());
  if (auto st = check_consistency(config, source_name); !st) return tl::unexpected(st.error());
  return config;
}

Result<Config> load_config(const std::string& path) {
  std::ifstream in(path);
  if (!std::filesystem::is_regular_file(path) || !in) return fail(path + ": cannot read config file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_config(text.str(), path);
}

std::string config_to_yaml(const Config& config) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  out << YAML::BeginMap;
  ConfigWriter writer(out);
  visit_config(writer, config);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace workzone
