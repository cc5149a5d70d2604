#include <gtest/gtest.h>

#include "workzone/config/config.hpp"

namespace workzone {
namespace {

TEST(Config, PaperPresetIsTheDocumentedStructDefaults) {
  auto parsed = parse_config("preset: paper\n", "t.yaml");
  ASSERT_TRUE(parsed) << parsed.error().message;
  const Config& c = *parsed;
  EXPECT_EQ(c.resolved_preset, "paper");
  EXPECT_DOUBLE_EQ(c.temporal.fusion.clip_gate, 0.45);
  EXPECT_DOUBLE_EQ(c.temporal.fusion.yolo_weight, 0.6);
  EXPECT_DOUBLE_EQ(c.temporal.fusion.ema_beta, 0.3);
  EXPECT_DOUBLE_EQ(c.temporal.state_machine.approach_threshold, 0.30);
  EXPECT_DOUBLE_EQ(c.temporal.state_machine.entry_threshold, 0.70);
  EXPECT_DOUBLE_EQ(c.temporal.state_machine.exit_threshold, 0.45);
  EXPECT_DOUBLE_EQ(c.temporal.state_machine.outside_confirm_s, 0.67);
  EXPECT_DOUBLE_EQ(c.temporal.state_machine.approach_timeout_s, 30.0);
  ASSERT_EQ(c.temporal.cue_groups.groups.size(), 4U);
}

TEST(Config, OverridesSubsetOfKeys) {
  auto c = parse_config("preset: paper\nfusion:\n  ema_beta: 0.5\nstate_machine:\n  entry_threshold: 0.8\n",
                        "t.yaml");
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_DOUBLE_EQ(c->temporal.fusion.ema_beta, 0.5);
  EXPECT_DOUBLE_EQ(c->temporal.fusion.clip_gate, 0.45);
  EXPECT_DOUBLE_EQ(c->temporal.state_machine.entry_threshold, 0.8);
}

TEST(Config, UnknownKeyIsAnErrorNamingKeyAndLine) {
  auto c = parse_config("fusion:\n  ema_betta: 0.5\n", "t.yaml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("t.yaml:2"), std::string::npos) << c.error().message;
  EXPECT_NE(c.error().message.find("fusion.ema_betta"), std::string::npos) << c.error().message;
}

TEST(Config, UnknownSectionIsAnError) {
  auto c = parse_config("fuson:\n  ema_beta: 0.5\n", "t.yaml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("unknown key 'fuson'"), std::string::npos) << c.error().message;
}

TEST(Config, OutOfRangeValueIsAnError) {
  auto c = parse_config("state_machine:\n  exit_threshold: 1.5\n", "t.yaml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("state_machine.exit_threshold = 1.5 is out of range [0, 1]"),
            std::string::npos)
      << c.error().message;
}

TEST(Config, WrongTypeIsAnError) {
  auto c = parse_config("fusion:\n  clip_gate: high\n", "t.yaml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("fusion.clip_gate must be a number"), std::string::npos)
      << c.error().message;
}

TEST(Config, MalformedYamlIsAnError) {
  auto c = parse_config("fusion: [1, 2\n", "t.yaml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("malformed YAML"), std::string::npos) << c.error().message;
}

TEST(Config, InconsistentThresholdsAreAnError) {
  // All three explicit, so the check does not depend on the preset's values.
  auto c = parse_config(
      "state_machine:\n  approach_threshold: 0.5\n  entry_threshold: 0.4\n  exit_threshold: 0.3\n", "t.yaml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("must not be below state_machine.approach_threshold"), std::string::npos)
      << c.error().message;
}

TEST(Config, CueGroupsOverrideAddAndRemove) {
  auto c = parse_config(
      "cue_groups:\n  personnel: []\n  lights: [Arrow Board]\n  equipment: [Work Vehicle]\n", "t.yaml");
  ASSERT_TRUE(c) << c.error().message;
  const auto& g = c->temporal.cue_groups.groups;
  ASSERT_EQ(g.size(), 4U);
  EXPECT_EQ(g[0].first, "channelization");
  EXPECT_EQ(g[2].first, "equipment");
  EXPECT_EQ(g[2].second, std::vector<std::string>{"Work Vehicle"});
  EXPECT_EQ(g[3].first, "lights");
}

TEST(Config, DumpRoundTrips) {
  Config c;
  c.temporal.fusion.ema_beta = 0.42;
  c.detector.kind = "onnx";
  auto back = parse_config(config_to_yaml(c), "dump");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_DOUBLE_EQ(back->temporal.fusion.ema_beta, 0.42);
  EXPECT_EQ(back->detector.kind, "onnx");
  EXPECT_EQ(back->temporal.cue_groups.groups, c.temporal.cue_groups.groups);
}

TEST(Config, BadChoiceIsAnError) {
  auto c = parse_config("detector:\n  kind: tensorrt\n", "t.yaml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("detector.kind = 'tensorrt' is not one of"), std::string::npos)
      << c.error().message;
}

// --- presets ---

void expect_temporal_eq(const TemporalConfig& a, const FusionConfig& f, const StateMachineConfig& m) {
  EXPECT_DOUBLE_EQ(a.fusion.clip_gate, f.clip_gate);
  EXPECT_DOUBLE_EQ(a.fusion.yolo_weight, f.yolo_weight);
  EXPECT_DOUBLE_EQ(a.fusion.ema_beta, f.ema_beta);
  EXPECT_DOUBLE_EQ(a.state_machine.approach_threshold, m.approach_threshold);
  EXPECT_DOUBLE_EQ(a.state_machine.entry_threshold, m.entry_threshold);
  EXPECT_DOUBLE_EQ(a.state_machine.exit_threshold, m.exit_threshold);
  EXPECT_DOUBLE_EQ(a.state_machine.outside_confirm_s, m.outside_confirm_s);
  EXPECT_DOUBLE_EQ(a.state_machine.approach_timeout_s, m.approach_timeout_s);
}

TEST(ConfigPreset, CuePresetDiffersFromThePapers) {
  // Otherwise the tests below could not tell the presets apart.
  EXPECT_NE(kCueTemporalPreset.state_machine.entry_threshold, StateMachineConfig{}.entry_threshold);
  EXPECT_NE(kCueTemporalPreset.state_machine.approach_threshold, StateMachineConfig{}.approach_threshold);
}

TEST(ConfigPreset, AutoWithoutModelAppliesTheCuePreset) {
  for (const char* yaml : {"", "preset: auto\n", "detector:\n  kind: auto\n", "detector:\n  kind: cue\n"}) {
    auto c = parse_config(yaml, "t.yaml");
    ASSERT_TRUE(c) << c.error().message;
    EXPECT_EQ(c->resolved_preset, "cue") << yaml;
    expect_temporal_eq(c->temporal, kCueTemporalPreset.fusion, kCueTemporalPreset.state_machine);
  }
  // Default construction is what an empty file gives (the CLI uses Config{} without --config).
  Config d;
  EXPECT_EQ(d.resolved_preset, "cue");
  expect_temporal_eq(d.temporal, kCueTemporalPreset.fusion, kCueTemporalPreset.state_machine);
}

TEST(ConfigPreset, AutoWithOnnxModelKeepsThePapers) {
  for (const char* yaml : {"detector:\n  model: yolo.onnx\n", "detector:\n  kind: onnx\n  model: y.onnx\n",
                           "detector:\n  kind: onnx\n"}) {
    auto c = parse_config(yaml, "t.yaml");
    ASSERT_TRUE(c) << c.error().message;
    EXPECT_EQ(c->resolved_preset, "paper") << yaml;
    expect_temporal_eq(c->temporal, FusionConfig{}, StateMachineConfig{});
  }
}

TEST(ConfigPreset, ExplicitPresetWinsOverDetector) {
  auto cue = parse_config("preset: cue\ndetector:\n  model: yolo.onnx\n", "t.yaml");
  ASSERT_TRUE(cue) << cue.error().message;
  EXPECT_EQ(cue->resolved_preset, "cue");
  expect_temporal_eq(cue->temporal, kCueTemporalPreset.fusion, kCueTemporalPreset.state_machine);
  auto paper = parse_config("preset: paper\n", "t.yaml");
  ASSERT_TRUE(paper) << paper.error().message;
  expect_temporal_eq(paper->temporal, FusionConfig{}, StateMachineConfig{});
}

TEST(ConfigPreset, ExplicitKeysWinOverThePreset) {
  // entry 0.9 must survive the cue preset; exit 0.5 is set too, so the pair stays consistent.
  auto c = parse_config(
      "state_machine:\n  entry_threshold: 0.9\n  exit_threshold: 0.5\nfusion:\n  ema_beta: 0.77\n", "t.yaml");
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->resolved_preset, "cue");
  EXPECT_DOUBLE_EQ(c->temporal.state_machine.entry_threshold, 0.9);
  EXPECT_DOUBLE_EQ(c->temporal.state_machine.exit_threshold, 0.5);
  EXPECT_DOUBLE_EQ(c->temporal.fusion.ema_beta, 0.77);
  // Unset keys still come from the preset.
  EXPECT_DOUBLE_EQ(c->temporal.state_machine.approach_threshold,
                   kCueTemporalPreset.state_machine.approach_threshold);
  EXPECT_DOUBLE_EQ(c->temporal.fusion.clip_gate, kCueTemporalPreset.fusion.clip_gate);
  // An explicit key equal to the paper's value is still explicit.
  auto same = parse_config("fusion:\n  ema_beta: 0.3\n", "t.yaml");
  ASSERT_TRUE(same) << same.error().message;
  EXPECT_DOUBLE_EQ(same->temporal.fusion.ema_beta, 0.3);
  EXPECT_DOUBLE_EQ(same->temporal.state_machine.entry_threshold,
                   kCueTemporalPreset.state_machine.entry_threshold);
}

TEST(ConfigPreset, ReplayWithAutoKeepsThePapersUnlessCueIsExplicit) {
  auto c = parse_config("fusion:\n  ema_beta: 0.5\n", "t.yaml");
  ASSERT_TRUE(c) << c.error().message;
  apply_preset(*c, /*replaying_perception=*/true);
  EXPECT_EQ(c->resolved_preset, "paper");
  EXPECT_DOUBLE_EQ(c->temporal.fusion.ema_beta, 0.5);  // explicit survives re-resolution
  EXPECT_DOUBLE_EQ(c->temporal.state_machine.entry_threshold, StateMachineConfig{}.entry_threshold);
  auto cue = parse_config("preset: cue\n", "t.yaml");
  ASSERT_TRUE(cue) << cue.error().message;
  apply_preset(*cue, /*replaying_perception=*/true);
  EXPECT_EQ(cue->resolved_preset, "cue");
  expect_temporal_eq(cue->temporal, kCueTemporalPreset.fusion, kCueTemporalPreset.state_machine);
}

TEST(ConfigPreset, DumpNamesTheResolvedPresetAndRoundTrips) {
  auto c = parse_config("", "t.yaml");
  ASSERT_TRUE(c) << c.error().message;
  const std::string yaml = config_to_yaml(*c);
  EXPECT_NE(yaml.find("preset auto resolved to cue"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("preset: cue"), std::string::npos) << yaml;
  // Reloaded with an ONNX model, the dumped (effective) values stay: the dump names the preset it used.
  auto back = parse_config(yaml, "dump");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->resolved_preset, "cue");
  expect_temporal_eq(back->temporal, kCueTemporalPreset.fusion, kCueTemporalPreset.state_machine);
}

TEST(ConfigPreset, UnknownPresetIsAnError) {
  auto c = parse_config("preset: yolo\n", "t.yaml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("preset = 'yolo' is not one of"), std::string::npos) << c.error().message;
}

// --- cue_scoring ---

TEST(ConfigCueScoring, CuePresetWeighsChannelizationAndPaperWeighsAllGroupsEqually) {
  auto cue = parse_config("", "t.yaml");
  ASSERT_TRUE(cue) << cue.error().message;
  const auto& s = cue->temporal.cue_scoring;
  EXPECT_DOUBLE_EQ(s.crowd_gain, kCueTemporalPreset.crowd_gain);
  ASSERT_EQ(s.group_weights.size(), 4U);
  EXPECT_EQ(s.group_weights[0].first, "channelization");
  EXPECT_DOUBLE_EQ(s.group_weights[0].second, kCueTemporalPreset.channelization_weight);
  auto paper = parse_config("preset: paper\n", "t.yaml");
  ASSERT_TRUE(paper) << paper.error().message;
  EXPECT_TRUE(paper->temporal.cue_scoring.group_weights.empty());
  EXPECT_DOUBLE_EQ(paper->temporal.cue_scoring.crowd_gain, 0.0);
}

TEST(ConfigCueScoring, ExplicitWeightsReplaceThePresetsAndRoundTrip) {
  auto c = parse_config("cue_scoring:\n  group_weights:\n    signage: 2.5\n", "t.yaml");
  ASSERT_TRUE(c) << c.error().message;
  const auto& w = c->temporal.cue_scoring.group_weights;
  ASSERT_EQ(w.size(), 1U);
  EXPECT_EQ(w[0], (std::pair<std::string, double>{"signage", 2.5}));
  EXPECT_DOUBLE_EQ(c->temporal.cue_scoring.crowd_gain, kCueTemporalPreset.crowd_gain);  // unset: preset
  auto back = parse_config(config_to_yaml(*c), "dump");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->temporal.cue_scoring.group_weights, w);
}

TEST(ConfigCueScoring, BadWeightsAreErrorsNamingTheKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"cue_scoring:\n  group_weights:\n    lights: 1\n", "cue_scoring.group_weights.lights names no group"},
      {"cue_scoring:\n  group_weights:\n    signage: -1\n",
       "cue_scoring.group_weights.signage = -1 is out of range"},
      {"cue_scoring:\n  group_weights:\n    signage: lots\n",
       "cue_scoring.group_weights.signage must be a number"},
      {"cue_scoring:\n  group_weights:\n    channelization: 0\n    signage: 0\n    equipment: 0\n"
       "    personnel: 0\n",
       "are all 0"},
      {"cue_scoring:\n  crowd_gain: 2\n", "cue_scoring.crowd_gain = 2 is out of range"},
      {"cue_scoring:\n  gain: 2\n", "unknown key 'cue_scoring.gain'"},
  };
  for (const auto& [yaml, expected] : cases) {
    auto c = parse_config(yaml, "t.yaml");
    ASSERT_FALSE(c) << yaml;
    EXPECT_NE(c.error().message.find(expected), std::string::npos) << c.error().message;
  }
  // The preset's weights name the default groups; removing one of them is not an error.
  auto removed = parse_config("cue_groups:\n  personnel: []\n", "t.yaml");
  EXPECT_TRUE(removed) << removed.error().message;
}

// --- detector.cue ---

TEST(ConfigCueDetector, DefaultsAreTheStructs) {
  auto c = parse_config("", "t.yaml");
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->cue_detector.process_width, CueDetectorConfig{}.process_width);
  EXPECT_EQ(c->cue_detector.orange_s_min, CueDetectorConfig{}.orange_s_min);
}

TEST(ConfigCueDetector, OverrideIsLoadedAndDumped) {
  auto c =
      parse_config("detector:\n  kind: cue\n  cue:\n    process_width: 480\n    min_score: 0.3\n", "t.yaml");
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->cue_detector.process_width, 480);
  EXPECT_DOUBLE_EQ(c->cue_detector.min_score, 0.3);
  EXPECT_EQ(c->cue_detector.lime_h_lo, CueDetectorConfig{}.lime_h_lo);
  auto back = parse_config(config_to_yaml(*c), "dump");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->cue_detector.process_width, 480);
}

TEST(ConfigCueDetector, UnknownKeyIsAnErrorNamingTheDottedKey) {
  auto c = parse_config("detector:\n  cue:\n    proces_width: 480\n", "t.yaml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("detector.cue.proces_width"), std::string::npos) << c.error().message;
  EXPECT_NE(c.error().message.find("t.yaml:3"), std::string::npos) << c.error().message;
}

TEST(ConfigCueDetector, CrossFieldRangesAreChecked) {
  // lime_h_lo above lime_h_hi passes each field's range but not validate().
  auto c = parse_config("detector:\n  cue:\n    lime_h_lo: 60\n    lime_h_hi: 40\n", "t.yaml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("detector.cue"), std::string::npos) << c.error().message;
}

}  // namespace
}  // namespace workzone
