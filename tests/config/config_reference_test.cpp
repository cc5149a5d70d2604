// docs/config.md is generated from the config structs' visit_fields; these tests keep it complete and
// current.
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "workzone/config/config.hpp"

namespace workzone {
namespace {

const std::string kConfigMd = std::string(WORKZONE_TEST_DATA_DIR) + "/../../docs/config.md";

TEST(ConfigReference, DocsConfigMdIsCurrent) {
  std::ifstream in(kConfigMd);
  ASSERT_TRUE(in) << kConfigMd << " is missing";
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_TRUE(text.str() == config_reference_markdown())
      << "docs/config.md is out of date: regenerate it with\n"
         "  build/dev/bin/workzone config --reference-markdown > docs/config.md";
}

TEST(ConfigReference, EveryKeyAndSectionHasADescription) {
  const ConfigReference ref = describe_config(Config{});
  ASSERT_GT(ref.rows().size(), 100U);
  for (const auto& row : ref.rows()) EXPECT_FALSE(row.doc.empty()) << row.key << " has no description";
  for (const auto& s : ref.sections())
    EXPECT_FALSE(s.doc.empty()) << "section " << s.name << " has no description";
}

void leaf_keys(const YAML::Node& node, const std::string& prefix, std::set<std::string>& out,
               const std::set<std::string>& mapping_keys) {
  for (const auto& kv : node) {
    const std::string key = prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
    if (kv.second.IsMap() && !mapping_keys.count(key))
      leaf_keys(kv.second, key, out, mapping_keys);
    else
      out.insert(key);
  }
}

TEST(ConfigReference, DocumentsEveryKeyTheConfigDumpHasWithItsValue) {
  // The dump (`workzone config`) and the reference come from the same visitors; a key in one but not the
  // other, or a default that differs, would mean a visitor that writes or describes the wrong field.
  const Config config;
  const ConfigReference ref = describe_config(config);
  std::set<std::string> documented, mappings;
  for (const auto& row : ref.rows()) {
    documented.insert(row.key);
    if (row.type.rfind("mapping", 0) == 0) mappings.insert(row.key);
  }
  std::set<std::string> dumped;
  const YAML::Node dump = YAML::Load(config_to_yaml(config));
  leaf_keys(dump, "", dumped, mappings);
  for (const auto& key : dumped) EXPECT_TRUE(documented.count(key)) << key << " is not in the reference";
  for (const auto& row : ref.rows()) {
    if (row.key.find("<context>") != std::string::npos) continue;  // open-ended entries, not in the dump
    EXPECT_TRUE(dumped.count(row.key)) << row.key << " is in the reference but not in the dump";
    if (row.type == "number" || row.type == "integer" || row.type == "choice" || row.type == "boolean") {
      YAML::Node n = YAML::Clone(dump);
      std::stringstream parts(row.key);
      std::string part;
      // reset() rebinds; operator= on a yaml-cpp node would write into the tree instead.
      while (std::getline(parts, part, '.')) n.reset(n[part]);
      ASSERT_TRUE(n.IsScalar()) << row.key;
      if (row.type == "number")
        EXPECT_DOUBLE_EQ(n.as<double>(), std::stod(row.default_value)) << row.key;
      else if (row.type == "choice" && row.key == "preset")
        EXPECT_EQ(n.Scalar(), "cue");  // the dump names the resolved preset
      else
        EXPECT_EQ(n.Scalar(), row.default_value) << row.key;
    }
  }
}

TEST(ConfigReference, EveryDefaultLiesInItsRange) {
  const ConfigReference ref = describe_config(Config{});
  for (const auto& row : ref.rows()) {
    if (row.type != "number" && row.type != "integer") continue;
    if (row.default_value.empty()) continue;  // unset override entries
    const auto to = row.range.find(" to ");
    ASSERT_NE(to, std::string::npos) << row.key << ": " << row.range;
    const double lo = std::stod(row.range.substr(0, to));
    const double hi = std::stod(row.range.substr(to + 4));
    const double v = std::stod(row.default_value);
    EXPECT_LE(lo, v) << row.key;
    EXPECT_LE(v, hi) << row.key;
  }
}

TEST(ConfigReference, PaperPresetValuesAreShownWhereTheyDiffer) {
  const std::string md = config_reference_markdown();
  EXPECT_NE(md.find("| `fusion.ema_beta` | number | 0.0328 (paper: 0.3) | 1e-06 to 1 |"), std::string::npos);
  EXPECT_NE(md.find("| `fusion.clip_gate` | number | 0.15 (paper: 0.45) | 0 to 1 |"), std::string::npos);
  EXPECT_NE(md.find("| `detector.confidence_threshold` | number | 0.25 | 0 to 1 |"),
            std::string::npos);  // the same in both
  EXPECT_NE(md.find("| `preset` | choice | auto | auto, paper, cue |"), std::string::npos);
  EXPECT_NE(md.find("| `detector.kind` | choice | auto | auto, cue, onnx |"), std::string::npos);
}

}  // namespace
}  // namespace workzone
