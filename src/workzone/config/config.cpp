#include "workzone/config/config.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

namespace workzone {
namespace {

template <typename V, typename C>
void visit_config(V& v, C& c) {
  v.choice("preset", c.preset, {kPresetAuto, kPresetPaper, kPresetCue},
           "Temporal preset: cue (for the cue detector), paper (for a trained YOLO); auto = cue when the cue "
           "detector runs, else paper");
  v.section(
      "fusion", [&](auto& s) { visit_fields(s, c.temporal.fusion); },
      "Fusion of c_yolo with the verifier's score, and the EMA");
  v.section(
      "state_machine", [&](auto& s) { visit_fields(s, c.temporal.state_machine); },
      "The hysteresis state machine on c_ema");
  v.named_lists(
      "cue_groups", c.temporal.cue_groups.groups,
      "Cue groups and their class names (a trailing * matches a prefix); listed groups replace or add, an "
      "empty list removes one");
  v.section(
      "cue_scoring", [&](auto& s) { visit_fields(s, c.temporal.cue_scoring); },
      "How the groups' best scores combine into c_yolo");
  v.section(
      "detector",
      [&](auto& s) {
        visit_fields(s, c.detector);
        s.section(
            "cue", [&](auto& q) { visit_fields(q, c.cue_detector); },
            "The training-free cue detector: MUTCD colours, shape and ground-plane tests, persistence");
      },
      "The object detector");
  v.section(
      "crop_verifier", [&](auto& s) { visit_fields(s, c.crop_verifier); },
      "The learned crop verifier: a CNN that re-scores the cue detector's proposals");
  v.section(
      "speed", [&](auto& s) { visit_fields(s, c.speed); },
      "Temporary speed limits read from signs and message boards (OCR)");
  v.section(
      "verifier", [&](auto& s) { visit_fields(s, c.verifier); }, "Scene verification (the paper's c_clip)");
  v.section(
      "scene_context", [&](auto& s) { visit_fields(s, c.scene_context); },
      "Scene context (highway, urban, suburban) and the parameters used in each");
}

// Collects the numeric fields of a config struct by key, so preset values can be copied field by field
// with the same key names the YAML uses. Named maps are copied whole by the caller.
struct NumberFields {
  std::vector<std::pair<std::string, double*>> fields;
  void number(const char* key, double& value, double, double, const char* = "") {
    fields.emplace_back(key, &value);
  }
  void named_numbers(const char*, NamedNumbers&, double, double, const char* = "") {}
};

template <typename T>
void copy_unset(const std::string& section, T& target, T source, const std::set<std::string>& explicit_keys) {
  NumberFields to;
  NumberFields from;
  visit_fields(to, target);
  visit_fields(from, source);
  for (std::size_t i = 0; i < to.fields.size(); ++i) {
    if (!explicit_keys.contains(section + "." + to.fields[i].first))
      *to.fields[i].second = *from.fields[i].second;
  }
}

void record_explicit_keys(const YAML::Node& root, const char* section, std::set<std::string>& keys) {
  const YAML::Node node = root[section];
  if (!node || !node.IsMap()) return;
  for (const auto& kv : node) keys.insert(std::string(section) + "." + kv.first.as<std::string>());
}

Status check_consistency(const Config& c, const std::string& source) {
  if (auto st = validate(c.cue_detector); !st) return fail(source + ": detector.cue: " + st.error().message);
  // A preset's weights may name groups a custom cue_groups removed; only weights the YAML set must match.
  const bool weights_explicit = c.explicit_temporal_keys.contains("cue_scoring.group_weights");
  for (const auto& [name, weight] : c.temporal.cue_scoring.group_weights) {
    if (!weights_explicit) break;
    const auto& groups = c.temporal.cue_groups.groups;
    if (std::none_of(groups.begin(), groups.end(), [&](const auto& g) { return g.first == name; })) {
      return fail(source + ": cue_scoring.group_weights." + name + " names no group of cue_groups");
    }
  }
  double weight_sum = 0.0;
  for (const auto& [name, members] : c.temporal.cue_groups.groups) {
    double weight = 1.0;
    for (const auto& [n, w] : c.temporal.cue_scoring.group_weights) {
      if (n == name) weight = w;
    }
    weight_sum += weight;
  }
  if (!c.temporal.cue_groups.groups.empty() && weight_sum <= 0.0) {
    return fail(source + ": cue_scoring.group_weights are all 0: c_yolo would always be 0");
  }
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
  if (c.verifier.type == "clip" &&
      (c.verifier.clip.image_encoder.empty() || c.verifier.clip.text_embeddings.empty()))
    return fail(source +
                ": verifier.type clip needs verifier.clip.image_encoder and verifier.clip.text_embeddings");
  if (auto st = validate(c.scene_context, c.temporal); !st) return fail(source + ": " + st.error().message);
  return {};
}

}  // namespace

TemporalConfig preset_temporal(const std::string& resolved) {
  TemporalConfig t;
  if (resolved == kPresetCue) {
    t.fusion = kCueTemporalPreset.fusion;
    t.state_machine = kCueTemporalPreset.state_machine;
    t.cue_scoring = cue_preset_scoring();
  }
  return t;
}

std::string resolve_preset(const Config& config, bool replaying_perception) {
  if (config.preset != kPresetAuto) return config.preset;
  // A replayed trace carries no record of which detector made it; keep the documented paper values.
  if (replaying_perception) return kPresetPaper;
  // Mirrors make_detector(): the cue detector runs for kind "cue" and for "auto" without a model.
  const DetectorConfig& d = config.detector;
  const bool cue_runs = d.kind == "cue" || (d.kind == "auto" && d.model.empty());
  return cue_runs ? kPresetCue : kPresetPaper;
}

void apply_preset(Config& config, bool replaying_perception) {
  config.resolved_preset = resolve_preset(config, replaying_perception);
  const TemporalConfig p = preset_temporal(config.resolved_preset);
  copy_unset("fusion", config.temporal.fusion, p.fusion, config.explicit_temporal_keys);
  copy_unset("state_machine", config.temporal.state_machine, p.state_machine, config.explicit_temporal_keys);
  copy_unset("cue_scoring", config.temporal.cue_scoring, p.cue_scoring, config.explicit_temporal_keys);
  if (!config.explicit_temporal_keys.contains("cue_scoring.group_weights")) {
    config.temporal.cue_scoring.group_weights = p.cue_scoring.group_weights;
  }
}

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
  // Read on top of the paper's values so that explicit keys land there, then fill the rest from the preset.
  config.temporal.fusion = FusionConfig{};
  config.temporal.state_machine = StateMachineConfig{};
  config.temporal.cue_scoring = CueScoringConfig{};
  ConfigReader reader(root, source_name);
  visit_config(reader, config);
  reader.check_unknown_keys();
  if (auto st = reader.status(); !st) return tl::unexpected(st.error());
  record_explicit_keys(root, "fusion", config.explicit_temporal_keys);
  record_explicit_keys(root, "state_machine", config.explicit_temporal_keys);
  record_explicit_keys(root, "cue_scoring", config.explicit_temporal_keys);
  apply_preset(config);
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
  // Every value below is the effective one, so the dump names the resolved preset: reloading it gives
  // the same values whatever detector later runs.
  Config shown = config;
  shown.preset = config.resolved_preset;
  if (config.preset != config.resolved_preset) {
    out << YAML::Comment("preset " + config.preset + " resolved to " + config.resolved_preset);
  }
  ConfigWriter writer(out);
  visit_config(writer, shown);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

namespace {

std::string cell(std::string s) {
  std::string out;
  for (const char ch : s) {
    if (ch == '|') out += '\\';
    out += ch;
  }
  return out;
}

std::string reference_table(const std::vector<ConfigReference::Row>& rows,
                            const std::vector<ConfigReference::Row>& paper, const std::string& section) {
  std::ostringstream md;
  bool header = false;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const ConfigReference::Row& r = rows[i];
    if (r.section != section) continue;
    if (!header) {
      md << "| key | type | default | range | description |\n|---|---|---|---|---|\n";
      header = true;
    }
    std::string def =
        r.default_value.empty() ? (r.type == "number" ? "(unset)" : "(empty)") : r.default_value;
    // Only the temporal sections come from the preset (`preset` itself is the choice, not a value of it).
    const bool from_preset =
        r.section == "fusion" || r.section == "state_machine" || r.section == "cue_scoring";
    if (from_preset && i < paper.size() && paper[i].key == r.key && paper[i].default_value != r.default_value)
      def +=
          " (paper: " + (paper[i].default_value.empty() ? std::string("(empty)") : paper[i].default_value) +
          ")";
    md << "| `" << r.key << "` | " << r.type << " | " << cell(def) << " | " << cell(r.range) << " | "
       << cell(r.doc) << " |\n";
  }
  if (header) md << "\n";
  return md.str();
}

}  // namespace

ConfigReference describe_config(const Config& config) {
  ConfigReference reference;
  Config c = config;
  visit_config(reference, c);
  return reference;
}

std::string config_reference_markdown() {
  const ConfigReference defaults = describe_config(Config{});
  Config paper_config;
  paper_config.preset = kPresetPaper;
  apply_preset(paper_config);
  const ConfigReference paper = describe_config(paper_config);

  std::ostringstream md;
  md << "# Configuration reference\n\n"
        "<!-- Generated by `workzone config --reference-markdown` from the descriptions in the config "
        "structs'\n"
        "     visit_fields (src/workzone/*/*config*.hpp, cue_detector.hpp, context_verifier.hpp, "
        "config.cpp).\n"
        "     Edit those, then regenerate; a test fails when this file is out of date. -->\n\n"
        "A YAML file given with `workzone run --config FILE` sets any subset of these keys; the rest keep "
        "their\n"
        "defaults. Unknown keys, wrong types and out-of-range values are load errors naming the file, the "
        "line\n"
        "and the key. `workzone config FILE` validates a file and prints the effective values, `workzone "
        "config`\n"
        "the defaults, and every run saves its effective configuration as `config.yaml` beside its "
        "outputs.\n\n"
        "**Presets.** The defaults of `fusion.*`, `state_machine.*` and `cue_scoring.*` come from `preset`. "
        "The\n"
        "defaults below are the `cue` preset's, which `preset: auto` selects when the cue detector runs "
        "(the\n"
        "default detector); where the `paper` preset (the paper's values, for a trained YOLO, and what "
        "`auto`\n"
        "selects for an ONNX detector or a replayed trace) differs, its value follows as \"paper: X\". A key "
        "set in\n"
        "the file always wins over the preset. Durations are in seconds of frame time, so a configuration "
        "means\n"
        "the same at any frame rate or stride.\n\n";
  md << "## Top level\n\n" << reference_table(defaults.rows(), paper.rows(), "");
  for (const ConfigReference::Section& s : defaults.sections()) {
    md << "## `" << s.name << "`\n\n";
    if (!s.doc.empty()) md << s.doc << ".\n\n";
    md << reference_table(defaults.rows(), paper.rows(), s.name);
  }
  std::string text = md.str();
  while (text.size() >= 2 && text.substr(text.size() - 2) == "\n\n") text.pop_back();
  return text;
}

}  // namespace workzone
