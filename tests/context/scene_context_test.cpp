// Scene context: the ONNX classifier on the fixture of tools/fixtures/scene_classifier.py (logits =
// 2 * per-channel means of the ImageNet-normalised input), the vote, and the presets applied to the core.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "workzone/config/config.hpp"
#include "workzone/context/scene_context_stage.hpp"

namespace workzone {
namespace {
namespace fs = std::filesystem;

const std::string kFixtures = WORKZONE_FIXTURE_DIR;

SceneContextConfig fixture_config(const std::string& model = "scene_classifier.onnx") {
  SceneContextConfig c;
  c.enabled = true;
  c.model = kFixtures + "/" + model;
  c.names = kFixtures + "/scene_names.txt";
  return c;
}

std::shared_ptr<InferenceRuntime> runtime() {
  auto rt = InferenceRuntime::create();
  return rt ? *rt : nullptr;
}

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("workzone_context_test_" + std::to_string(getpid()));
  fs::create_directories(p);
  return p / name;
}

// Hand computation: softmax of 2 * ((rgb / 255 - mean) / std).
std::vector<double> expected_probabilities(double r, double g, double b) {
  const double mean[3] = {0.485, 0.456, 0.406};
  const double stdv[3] = {0.229, 0.224, 0.225};
  const double rgb[3] = {r, g, b};
  std::vector<double> l(3);
  double sum = 0;
  for (int c = 0; c < 3; ++c) sum += std::exp(l[c] = 2.0 * (rgb[c] / 255.0 - mean[c]) / stdv[c]);
  for (double& x : l) x = std::exp(x) / sum;
  return l;
}

TEST(SceneLabels, OnePerLineOrYaml) {
  auto lines = load_scene_labels(kFixtures + "/scene_names.txt");
  ASSERT_TRUE(lines) << lines.error().message;
  EXPECT_EQ(*lines, (std::vector<std::string>{"highway", "urban", "suburban"}));
  const fs::path yaml = scratch("names.yaml");
  std::ofstream(yaml) << "- highway\n- suburban\n- urban\n";
  auto list = load_scene_labels(yaml.string());
  ASSERT_TRUE(list) << list.error().message;
  EXPECT_EQ(*list, (std::vector<std::string>{"highway", "suburban", "urban"}));
  const fs::path bad = scratch("bad_names.txt");
  std::ofstream(bad) << "highway\nparking lot\n";
  auto b = load_scene_labels(bad.string());
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("label 'parking lot' is not a scene context"), std::string::npos)
      << b.error().message;
}

TEST(SceneLabels, Softmax) {
  const auto p = softmax({1.0F, 2.0F, 3.0F});
  EXPECT_NEAR(p[0], 0.09003057, 1e-8);
  EXPECT_NEAR(p[2], 0.66524096, 1e-8);
}

#ifdef WORKZONE_HAVE_ORT
TEST(OnnxSceneClassifier, LabelAndProbabilityOfSolidFrames) {
  auto c = make_onnx_scene_classifier(runtime(), fixture_config());
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ((*c)->name(), "onnx:scene_classifier.onnx");
  struct Case {
    cv::Scalar bgr;
    double r, g, b;
    const char* label;
    double probability;  // numpy, same formula
  };
  const Case cases[] = {{cv::Scalar(30, 30, 220), 220, 30, 30, "highway", 0.99537678},
                        {cv::Scalar(40, 200, 30), 30, 200, 40, "urban", 0.99208449},
                        {cv::Scalar(210, 40, 20), 20, 40, 210, "suburban", 0.99761281}};
  for (const Case& k : cases) {
    cv::Mat frame(406, 722, CV_8UC3, k.bgr);
    auto out = (*c)->classify(frame);
    ASSERT_TRUE(out) << out.error().message;
    EXPECT_EQ(out->label, k.label);
    EXPECT_NEAR(out->probability, k.probability, 1e-5) << k.label;
    const auto p = expected_probabilities(k.r, k.g, k.b);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(out->probabilities[i], p[i], 1e-5) << k.label << " " << i;
  }
}

TEST(OnnxSceneClassifier, RefusesFourLogitsForThreeNames) {
  auto c = make_onnx_scene_classifier(runtime(), fixture_config("scene_wrong_output.onnx"));
  ASSERT_FALSE(c);
  const std::string& m = c.error().message;
  EXPECT_NE(m.find("scene_wrong_output.onnx: scene classifier output [1, 4] has 4 logits but"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("scene_names.txt has 3 labels"), std::string::npos) << m;
}

TEST(OnnxSceneClassifier, RefusesNonImageInput) {
  auto c = make_onnx_scene_classifier(runtime(), fixture_config("scene_wrong_input.onnx"));
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("input [1, 1, 224, 224] is not [1, 3, 224, 224]"), std::string::npos)
      << c.error().message;
}
#endif

TEST(OnnxSceneClassifier, MissingModelNamesTheFile) {
  auto c = make_onnx_scene_classifier(runtime(), fixture_config("no_such_scene.onnx"));
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("no_such_scene.onnx"), std::string::npos) << c.error().message;
}

TEST(ContextVote, MajorityOverTheWindowTiesKeepTheCurrentLabel) {
  ContextVote vote(5);
  EXPECT_EQ(vote.current(), "");
  EXPECT_EQ(vote.add("urban"), "urban");
  EXPECT_EQ(vote.add("highway"), "urban");    // 1:1 tie keeps urban
  EXPECT_EQ(vote.add("highway"), "highway");  // 2:1
  EXPECT_EQ(vote.add("urban"), "highway");    // 2:2 tie keeps highway
  EXPECT_EQ(vote.add("urban"), "urban");      // u h h u u: 3:2
  EXPECT_EQ(vote.add("suburban"), "urban");   // h h u u s: 2:2:1 tie keeps urban
  EXPECT_EQ(vote.add("highway"), "urban");    // h u u s h: 2:2:1 keeps urban
  EXPECT_EQ(vote.add("highway"), "urban");    // u u s h h: 2:1:2 keeps urban
  EXPECT_EQ(vote.add("highway"), "highway");  // u s h h h: 3
  // A tie the current label is not part of goes to the most recent of the tied labels.
  ContextVote two(2);
  EXPECT_EQ(two.add("urban"), "urban");
  EXPECT_EQ(two.add("highway"), "urban");      // u h: keeps urban
  EXPECT_EQ(two.add("suburban"), "suburban");  // h s: urban is out of the window; s is the most recent
}

// A scripted classifier: returns the labels in order, one per call.
class ScriptedClassifier : public SceneClassifier {
 public:
  explicit ScriptedClassifier(std::vector<std::string> script) : script_(std::move(script)) {}
  std::string name() const override { return "scripted"; }
  const std::vector<std::string>& labels() const override { return labels_; }
  Result<SceneClassification> classify(const cv::Mat&) override {
    SceneClassification c;
    c.label = script_.at(next_++);
    c.probability = 0.9;
    return c;
  }
  int calls() const { return static_cast<int>(next_); }

 private:
  std::vector<std::string> script_;
  std::vector<std::string> labels_ = {"highway", "urban", "suburban"};
  std::size_t next_ = 0;
};

TEST(SceneContextStage, PresetFollowsTheSmoothedLabelWithoutResettingState) {
  SceneContextConfig config;
  config.every_n_frames = 2;
  config.vote_window = 3;
  config.presets["highway"].state_machine = {{"entry_threshold", 0.5}, {"exit_threshold", 0.3}};
  config.presets["highway"].fusion = {{"clip_gate", 0.35}};
  config.presets["urban"].state_machine = {{"approach_threshold", 0.4}};
  TemporalConfig base;  // paper values: approach 0.30, entry 0.70, exit 0.45, clip_gate 0.45
  TemporalCore core(base);
  auto owned = std::make_unique<ScriptedClassifier>(
      std::vector<std::string>{"highway", "urban", "urban", "urban", "highway", "highway"});
  ScriptedClassifier* scripted = owned.get();
  SceneContextStage stage(std::move(owned), config, base);
  const cv::Mat frame(8, 8, CV_8UC3, cv::Scalar(0, 0, 0));
  const std::vector<Detection> strong = {
      {"Cone", 1.0F, {}}, {"Arrow Board", 1.0F, {}}, {"Worker", 1.0F, {}}, {"Work Vehicle", 1.0F, {}}};

  std::vector<std::string> labels;
  std::vector<double> entry, approach, gate;
  for (int f = 0; f < 12; ++f) {
    auto s = stage.step(frame, core);
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_EQ(s->classification.has_value(), f % 2 == 0) << f;
    labels.push_back(s->label);
    entry.push_back(core.state_machine().entry_threshold);
    approach.push_back(core.state_machine().approach_threshold);
    gate.push_back(core.fusion().clip_gate);
    core.step(FramePerception{f, f / 10.0, strong, std::nullopt});
  }
  EXPECT_EQ(scripted->calls(), 6);  // frames 0, 2, 4, 6, 8, 10
  // Votes (window 3): h -> h; h u -> h (tie keeps); h u u -> u; u u u -> u; u u h -> u; u h h -> h.
  const std::vector<std::string> want = {"highway", "highway", "highway", "highway", "urban",   "urban",
                                         "urban",   "urban",   "urban",   "urban",   "highway", "highway"};
  EXPECT_EQ(labels, want);
  EXPECT_EQ(stage.changes(), 3);  // "" -> highway -> urban -> highway
  // Highway: its two thresholds and the gate; approach keeps the base value.
  EXPECT_DOUBLE_EQ(entry[0], 0.5);
  EXPECT_DOUBLE_EQ(approach[0], 0.30);
  EXPECT_DOUBLE_EQ(gate[0], 0.35);
  // Urban: only approach changes; entry and the gate go back to the base values.
  EXPECT_DOUBLE_EQ(entry[4], 0.70);
  EXPECT_DOUBLE_EQ(approach[4], 0.4);
  EXPECT_DOUBLE_EQ(gate[4], 0.45);
  EXPECT_DOUBLE_EQ(entry[10], 0.5);
  // The core kept its state through the switches: c = 1.0 every frame, EMA 0.3 -> INSIDE, never reset.
  EXPECT_EQ(core.step(FramePerception{12, 1.2, strong, std::nullopt}).state, ZoneState::kInside);
}

TEST(SceneContextStage, ThresholdChangeTakesEffectOnTheNextStep) {
  // EMA reaches 0.657 after 3 frames of c = 1 with beta 0.3: below the paper's entry 0.70, above 0.5.
  TemporalConfig base;
  TemporalCore core(base);
  const std::vector<Detection> strong = {
      {"Cone", 1.0F, {}}, {"Arrow Board", 1.0F, {}}, {"Worker", 1.0F, {}}, {"Work Vehicle", 1.0F, {}}};
  TemporalOutput out;
  for (int f = 0; f < 3; ++f) out = core.step(FramePerception{f, f / 10.0, strong, std::nullopt});
  EXPECT_NEAR(out.c_ema, 1.0 - std::pow(0.7, 3), 1e-12);
  EXPECT_NE(out.state, ZoneState::kInside);
  StateMachineConfig lower = base.state_machine;
  lower.entry_threshold = 0.5;
  lower.exit_threshold = 0.3;
  core.set_parameters(base.fusion, lower);
  out = core.step(FramePerception{3, 0.3, strong, std::nullopt});
  EXPECT_NEAR(out.c_ema, 1.0 - std::pow(0.7, 4), 1e-12);  // EMA kept, not reset
  EXPECT_EQ(out.state, ZoneState::kInside);
}

// The stage returns the parameter change and leaves applying it to the caller.
TEST(SceneContextStage, ReturnsTheParameterChangeOnlyWhenTheLabelChanges) {
  SceneContextConfig config;
  config.every_n_frames = 1;
  config.vote_window = 1;
  config.presets["highway"].state_machine = {{"entry_threshold", 0.5}};
  TemporalConfig base;
  SceneContextStage stage(
      std::make_unique<ScriptedClassifier>(std::vector<std::string>{"highway", "highway", "urban"}), config,
      base);
  const cv::Mat frame(8, 8, CV_8UC3, cv::Scalar(0, 0, 0));
  auto first = stage.step(frame);
  ASSERT_TRUE(first) << first.error().message;
  ASSERT_TRUE(first->parameters.has_value());
  EXPECT_DOUBLE_EQ(first->parameters->state_machine.entry_threshold, 0.5);
  EXPECT_DOUBLE_EQ(first->parameters->state_machine.exit_threshold, base.state_machine.exit_threshold);
  auto same = stage.step(frame);
  ASSERT_TRUE(same);
  EXPECT_FALSE(same->changed);
  EXPECT_FALSE(same->parameters.has_value());
  auto urban = stage.step(frame);  // no preset: back to the base values
  ASSERT_TRUE(urban);
  ASSERT_TRUE(urban->parameters.has_value());
  EXPECT_DOUBLE_EQ(urban->parameters->state_machine.entry_threshold, base.state_machine.entry_threshold);
}

TEST(SceneContextConfig, PresetsLoadOnlyTheNamedKeys) {
  auto c = parse_config(
      "scene_context:\n  enabled: true\n  model: s.onnx\n  names: n.txt\n  every_n_frames: 10\n"
      "  vote_window: 7\n  presets:\n    highway:\n      state_machine: {entry_threshold: 0.55, "
      "exit_threshold: 0.3}\n"
      "    urban:\n      fusion: {clip_gate: 0.5, yolo_weight: 0.7}\n",
      "ctx.yaml");
  ASSERT_TRUE(c) << c.error().message;
  const auto& sc = c->scene_context;
  EXPECT_TRUE(sc.enabled);
  EXPECT_EQ(sc.every_n_frames, 10);
  EXPECT_EQ(sc.vote_window, 7);
  ASSERT_EQ(sc.presets.size(), 2U);
  EXPECT_EQ(sc.presets.at("highway").state_machine.size(), 2U);
  EXPECT_TRUE(sc.presets.at("highway").fusion.empty());
  EXPECT_DOUBLE_EQ(sc.presets.at("urban").fusion.at("yolo_weight"), 0.7);
  const TemporalConfig hw = apply_overrides(c->temporal, sc.presets.at("highway"));
  EXPECT_DOUBLE_EQ(hw.state_machine.entry_threshold, 0.55);
  EXPECT_DOUBLE_EQ(hw.state_machine.approach_threshold, c->temporal.state_machine.approach_threshold);
  EXPECT_DOUBLE_EQ(hw.fusion.clip_gate, c->temporal.fusion.clip_gate);
  // The dump lists the same presets and reloads to the same values.
  auto again = parse_config(config_to_yaml(*c), "dump.yaml");
  ASSERT_TRUE(again) << again.error().message << "\n" << config_to_yaml(*c);
  EXPECT_EQ(again->scene_context.presets.at("highway").state_machine, sc.presets.at("highway").state_machine);
  EXPECT_EQ(again->scene_context.presets.at("urban").fusion, sc.presets.at("urban").fusion);
  // Defaults: off, no presets.
  auto d = parse_config("", "empty.yaml");
  ASSERT_TRUE(d);
  EXPECT_FALSE(d->scene_context.enabled);
  EXPECT_EQ(d->scene_context.every_n_frames, 15);
  EXPECT_EQ(d->scene_context.vote_window, 5);
  EXPECT_TRUE(d->scene_context.presets.empty());
}

TEST(SceneContextConfig, LoadErrors) {
  const auto error = [](const std::string& yaml) {
    auto c = parse_config(yaml, "ctx.yaml");
    return c ? std::string("(loaded)") : c.error().message;
  };
  std::string m = error("scene_context:\n  presets:\n    highway:\n      state_machine: {entry_th: 0.5}\n");
  EXPECT_NE(m.find("unknown key 'scene_context.presets.highway.state_machine.entry_th'"), std::string::npos)
      << m;
  m = error("scene_context:\n  presets:\n    rural: {}\n");
  EXPECT_NE(m.find("unknown key 'scene_context.presets.rural'"), std::string::npos) << m;
  m = error("scene_context:\n  presets:\n    urban:\n      fusion: {clip_gate: 1.5}\n");
  EXPECT_NE(m.find("scene_context.presets.urban.fusion.clip_gate = 1.5 is out of range [0, 1]"),
            std::string::npos)
      << m;
  m = error("scene_context:\n  presets:\n    urban:\n      state_machine: {exit_threshold: 0.9}\n");
  EXPECT_NE(m.find("scene_context.presets.urban: state_machine.exit_threshold (0.900000) must not be above"),
            std::string::npos)
      << m;
  m = error("scene_context:\n  enabled: true\n  names: n.txt\n");
  EXPECT_NE(m.find("scene_context.model is not set"), std::string::npos) << m;
  m = error("scene_context:\n  every_n_frames: 0\n");
  EXPECT_NE(m.find("scene_context.every_n_frames = 0 is out of range"), std::string::npos) << m;
}

}  // namespace
}  // namespace workzone
