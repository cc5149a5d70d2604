#include <gtest/gtest.h>

#include "workzone/config/config.hpp"

namespace workzone {
namespace {

TEST(Config, DefaultsAreThePapers) {
  Config c;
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
  auto c = parse_config("fusion:\n  ema_beta: 0.5\nstate_machine:\n  entry_threshold: 0.8\n", "t.yaml");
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
  auto c = parse_config("state_machine:\n  entry_threshold: 0.4\n", "t.yaml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("exit_threshold"), std::string::npos) << c.error().message;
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

}  // namespace
}  // namespace workzone
