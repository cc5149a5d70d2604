// Gating and cadence of the verifier stage, and the verifier/scene-context config sections.
#include <gtest/gtest.h>

#include "workzone/config/config.hpp"
#include "workzone/verify/verifier_factory.hpp"
#include "workzone/verify/verifier_stage.hpp"

namespace workzone {
namespace {

// Returns 0.1, 0.2, 0.3, ... on successive calls and records the frame it was called on.
class CountingVerifier : public SceneVerifier {
 public:
  explicit CountingVerifier(std::vector<int>* calls) : calls_(calls) {}
  std::string name() const override { return "counting"; }
  Result<double> verify(const cv::Mat& frame, const std::vector<Detection>&) override {
    calls_->push_back(frame.at<cv::Vec3b>(0, 0)[0]);  // the test writes the frame number into pixel (0, 0)
    return 0.1 * static_cast<double>(calls_->size());
  }

 private:
  std::vector<int>* calls_;
};

// Default cue groups: c_yolo = (channelization + signage + equipment + personnel maxima) / 4.
const std::vector<Detection> kAbove = {
    {"Cone", 0.9F, {}}, {"Arrow Board", 0.9F, {}}, {"Worker", 0.9F, {}}};           // 0.675
const std::vector<Detection> kBelow = {{"Cone", 0.9F, {}}};                         // 0.225
const std::vector<Detection> kAtHalf = {{"Cone", 1.0F, {}}, {"Worker", 1.0F, {}}};  // 0.5

cv::Mat frame_numbered(int n) {
  cv::Mat m(4, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  m.at<cv::Vec3b>(0, 0)[0] = static_cast<unsigned char>(n);
  return m;
}

TEST(VerifierStage, EveryThirdFrameAboveTheGateReusingTheLastScore) {
  std::vector<int> calls;
  VerifierStage stage(std::make_unique<CountingVerifier>(&calls), CueScorer(CueGroupsConfig{}), 3);
  std::vector<std::optional<double>> c_clip;
  for (int f = 0; f < 8; ++f) {
    auto s = stage.step(frame_numbered(f), kAbove, 0.45);
    ASSERT_TRUE(s);
    c_clip.push_back(*s);
  }
  EXPECT_EQ(calls, (std::vector<int>{0, 3, 6}));
  EXPECT_EQ(stage.calls(), 3);
  const std::vector<double> expected = {0.1, 0.1, 0.1, 0.2, 0.2, 0.2, 0.3, 0.3};
  for (int f = 0; f < 8; ++f) {
    ASSERT_TRUE(c_clip[f].has_value()) << f;
    EXPECT_NEAR(*c_clip[f], expected[f], 1e-12) << f;
  }
}

TEST(VerifierStage, NeverCalledAtOrBelowTheGate) {
  std::vector<int> calls;
  VerifierStage stage(std::make_unique<CountingVerifier>(&calls), CueScorer(CueGroupsConfig{}), 3);
  // Gate 0.5. Frames 0-1 below, 2 exactly at the gate (c_yolo 0.5 is not > 0.5), 3 above, 4 below,
  // 5-7 above, 8 below.
  const std::vector<const std::vector<Detection>*> dets = {&kBelow, &kBelow, &kAtHalf, &kAbove, &kBelow,
                                                           &kAbove, &kAbove, &kAbove,  &kBelow};
  std::vector<std::optional<double>> c_clip;
  for (int f = 0; f < static_cast<int>(dets.size()); ++f) {
    auto s = stage.step(frame_numbered(f), *dets[f], 0.5);
    ASSERT_TRUE(s);
    c_clip.push_back(*s);
  }
  // The gate opens on frame 3: verified at once; 5 reuses it (2 frames later); 6 is 3 frames later.
  EXPECT_EQ(calls, (std::vector<int>{3, 6}));
  EXPECT_FALSE(c_clip[0] || c_clip[1] || c_clip[2] || c_clip[4] || c_clip[8]);
  EXPECT_NEAR(c_clip[3].value_or(-1), 0.1, 1e-12);
  EXPECT_NEAR(c_clip[5].value_or(-1), 0.1, 1e-12);
  EXPECT_NEAR(c_clip[6].value_or(-1), 0.2, 1e-12);
  EXPECT_NEAR(c_clip[7].value_or(-1), 0.2, 1e-12);
}

TEST(VerifierStage, EveryFrameWithKOne) {
  std::vector<int> calls;
  VerifierStage stage(std::make_unique<CountingVerifier>(&calls), CueScorer(CueGroupsConfig{}), 1);
  for (int f = 0; f < 4; ++f) ASSERT_TRUE(stage.step(frame_numbered(f), kAbove, 0.45));
  EXPECT_EQ(calls, (std::vector<int>{0, 1, 2, 3}));
  // A lower gate (as a scene-context preset may set) lets weaker evidence through.
  ASSERT_TRUE(stage.step(frame_numbered(4), kBelow, 0.2));
  EXPECT_EQ(calls.size(), 5U);
}

// Given c_yolo (the temporal core's), the stage gates on it, not on its own scoring of the detections.
TEST(VerifierStage, GatesOnTheGivenCYolo) {
  std::vector<int> calls;
  VerifierStage stage(std::make_unique<CountingVerifier>(&calls), 1);
  auto below = stage.step(frame_numbered(0), kAbove, 0.45, 0.45);  // at the gate: not verified
  ASSERT_TRUE(below);
  EXPECT_FALSE(below->has_value());
  auto above = stage.step(frame_numbered(1), kBelow, 0.46, 0.45);
  ASSERT_TRUE(above);
  EXPECT_NEAR(above->value_or(-1), 0.1, 1e-12);
  EXPECT_EQ(calls, (std::vector<int>{1}));
  // Without a scorer the detections alone cannot be gated.
  EXPECT_FALSE(stage.step(frame_numbered(2), kAbove, 0.45));
}

TEST(VerifierConfig, AutoIsTheContextVerifierForTheCueDetectorOnlyAndRoundTrips) {
  auto c = parse_config("", "test.yaml");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->verifier.type, "auto");
  EXPECT_EQ(c->verifier.every_n_frames, 3);
  EXPECT_EQ(c->verifier.clip.score, kClipScoreSigmoidDiff);
  EXPECT_DOUBLE_EQ(c->verifier.clip.k, 3.0);
  EXPECT_EQ(resolve_verifier(*c), "context");
  auto context = make_verifier(*c, nullptr);
  ASSERT_TRUE(context) << context.error().message;
  ASSERT_NE(*context, nullptr);
  EXPECT_EQ((*context)->name(), "context");
  // A replayed trace may come from any detector: auto verifies nothing there, as preset auto keeps the
  // paper's values.
  EXPECT_EQ(resolve_verifier(*c, /*replaying_perception=*/true), "none");
  auto replay = make_verifier(*c, nullptr, /*replaying_perception=*/true);
  ASSERT_TRUE(replay);
  EXPECT_EQ(*replay, nullptr);
  auto onnx = parse_config("detector:\n  model: yolo.onnx\n", "test.yaml");
  ASSERT_TRUE(onnx) << onnx.error().message;
  EXPECT_EQ(resolve_verifier(*onnx), "none");
  auto none = parse_config("verifier:\n  type: none\n", "test.yaml");
  ASSERT_TRUE(none) << none.error().message;
  auto made = make_verifier(*none, nullptr);
  ASSERT_TRUE(made);
  EXPECT_EQ(*made, nullptr);
  auto tuned = parse_config("verifier:\n  type: context\n  context:\n    pixel_weight: 0.5\n", "test.yaml");
  ASSERT_TRUE(tuned) << tuned.error().message;
  EXPECT_DOUBLE_EQ(tuned->verifier.context.pixel_weight, 0.5);
  auto tuned_again = parse_config(config_to_yaml(*tuned), "dump.yaml");
  ASSERT_TRUE(tuned_again) << tuned_again.error().message;
  EXPECT_DOUBLE_EQ(tuned_again->verifier.context.pixel_weight, 0.5);

  auto clip = parse_config(
      "verifier:\n  type: clip\n  every_n_frames: 5\n  clip:\n    image_encoder: enc.onnx\n"
      "    text_embeddings: emb.json\n    score: cosine\n    k: 7\n",
      "test.yaml");
  ASSERT_TRUE(clip) << clip.error().message;
  EXPECT_EQ(clip->verifier.type, "clip");
  EXPECT_EQ(clip->verifier.every_n_frames, 5);
  EXPECT_EQ(clip->verifier.clip.image_encoder, "enc.onnx");
  EXPECT_EQ(clip->verifier.clip.score, "cosine");
  EXPECT_DOUBLE_EQ(clip->verifier.clip.k, 7.0);
  auto again = parse_config(config_to_yaml(*clip), "dump.yaml");
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->verifier.clip.text_embeddings, "emb.json");
  EXPECT_EQ(again->verifier.every_n_frames, 5);
}

TEST(VerifierConfig, LoadErrors) {
  const auto error = [](const std::string& yaml) {
    auto c = parse_config(yaml, "bad.yaml");
    return c ? std::string("(loaded)") : c.error().message;
  };
  std::string m = error("verifier:\n  type: vlm\n");
  EXPECT_NE(m.find("verifier.type = 'vlm' is not one of: auto, none, clip, context"), std::string::npos) << m;
  m = error("verifier:\n  context:\n    pixel_weight: 2\n");
  EXPECT_NE(m.find("verifier.context.pixel_weight = 2 is out of range"), std::string::npos) << m;
  m = error("verifier:\n  every_n_frames: 0\n");
  EXPECT_NE(m.find("verifier.every_n_frames = 0 is out of range"), std::string::npos) << m;
  m = error("verifier:\n  clip:\n    score: softmax\n");
  EXPECT_NE(m.find("verifier.clip.score = 'softmax' is not one of: cosine, sigmoid_diff"), std::string::npos)
      << m;
  m = error("verifier:\n  clip:\n    encoder: x.onnx\n");
  EXPECT_NE(m.find("unknown key 'verifier.clip.encoder'"), std::string::npos) << m;
  m = error("verifier:\n  type: clip\n");
  EXPECT_NE(m.find("verifier.type clip needs verifier.clip.image_encoder"), std::string::npos) << m;
}

}  // namespace
}  // namespace workzone
