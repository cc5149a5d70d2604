#include <cmath>

#include <gtest/gtest.h>

#include "workzone/verify/context_verifier.hpp"

namespace workzone {
namespace {

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

// 320x180 grey frame; at process width 160 every measurement below is exact in the halved image.
cv::Mat grey_frame() { return cv::Mat(180, 320, CV_8UC3, cv::Scalar(128, 128, 128)); }

TEST(ContextVerifier, WedgeRatioCountsOnlyOrangeInTheLateralGroundWedges) {
  ContextVerifier v;
  cv::Mat frame = grey_frame();
  const cv::Scalar orange(0, 100, 255);  // BGR of MUTCD-like orange: H ~12, S 255, V 255
  // In the left wedge below the horizon: 20x20 px -> 10x10 at half resolution.
  frame(cv::Rect(10, 120, 20, 20)).setTo(orange);
  // Above the horizon (a facade) and in the centre of the road ahead: neither counts.
  frame(cv::Rect(10, 20, 40, 40)).setTo(orange);
  frame(cv::Rect(150, 130, 20, 20)).setTo(orange);
  auto f = v.features(frame, {});
  ASSERT_TRUE(f) << f.error().message;
  // Wedges at 160x90: horizon row 45, each wedge 56 px wide (0.35 * 160) x 45 rows.
  EXPECT_NEAR(f->wedge_orange_ratio, 100.0 / (2 * 56 * 45), 1e-9);
  EXPECT_DOUBLE_EQ(f->alongside, 0.0);
}

TEST(ContextVerifier, UsesTheCueDetectorsOrangeWindow) {
  cv::Mat frame = grey_frame();
  frame(cv::Rect(10, 120, 20, 20)).setTo(cv::Scalar(0, 100, 255));  // H ~12
  CueDetectorConfig narrow;
  narrow.orange_h_hi = 8;  // detector.cue.orange_h_hi: this orange is no longer orange for either stage
  ContextVerifier v(ContextVerifierConfig{}, narrow);
  auto f = v.features(frame, {});
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_DOUBLE_EQ(f->wedge_orange_ratio, 0.0);
}

TEST(ContextVerifier, AlongsideIsClosenessTimesLateralOffsetOfTheBestDevice) {
  ContextVerifierConfig config;  // pixel_weight 0: the score is the alongside term
  ContextVerifier v(config);
  const std::vector<Detection> dets = {
      // Bottom at row 162 of 180: closeness (162 - 90) / 90 = 0.8; centre x 272: lateral 112 / 160 = 0.7.
      {"Cone", 0.9F, cv::Rect2f(262, 122, 20, 40)},
      // Straight ahead and far: ~0.
      {"Drum", 0.9F, cv::Rect2f(155, 80, 10, 20)},
      // Not channelization: ignored even though it is at the frame's edge.
      {"Worker", 0.9F, cv::Rect2f(300, 100, 20, 80)},
  };
  auto f = v.features(grey_frame(), dets);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_NEAR(f->alongside, 0.8 * 0.7, 1e-6);
  auto s = v.verify(grey_frame(), dets);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_NEAR(*s, sigmoid(config.alongside_k * (0.56 - config.alongside_center)), 1e-6);
  EXPECT_EQ(v.name(), "context");
}

TEST(ContextVerifier, PixelWeightBlendsTheTwoTerms) {
  ContextVerifierConfig config;
  config.pixel_weight = 0.25;
  ContextVerifier v(config);
  const ContextFeatures f{.wedge_orange_ratio = 0.05, .alongside = 0.3};
  const double expected = 0.25 * sigmoid(config.pixel_k * (0.05 - config.pixel_center)) +
                          0.75 * sigmoid(config.alongside_k * (0.3 - config.alongside_center));
  EXPECT_NEAR(v.score_of(f), expected, 1e-12);
}

TEST(ContextVerifier, BadFramesAreErrors) {
  ContextVerifier v;
  EXPECT_FALSE(v.verify(cv::Mat(), {}));
  auto grey = v.verify(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), {});
  ASSERT_FALSE(grey);
  EXPECT_NE(grey.error().message.find("3-channel"), std::string::npos);
}

}  // namespace
}  // namespace workzone
