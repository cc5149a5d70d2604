#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "workzone/speed/text_regions.hpp"

namespace workzone {
namespace {

// A grey frame with a textured block (a sign assembly and the scenery beside it) at `at`.
cv::Mat frame_with_block(cv::Point at) {
  cv::Mat frame(540, 960, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::RNG rng(7);
  cv::Mat block(70, 120, CV_8UC3);
  rng.fill(block, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(block, block, {5, 5}, 1.5);
  block.copyTo(frame(cv::Rect(at, block.size())));
  return frame;
}

TEST(TextRegionTracker, FollowsItsRegionIntoTheNextFrame) {
  TextRegionTracker regions;
  const auto box =
      regions.add(frame_with_block({400, 200}), 0, cv::Rect2f(420, 215, 80, 40), SignKind::kStaticSign);
  ASSERT_TRUE(box.has_value());
  const cv::Rect2f was = box->box;
  regions.update(frame_with_block({406, 203}), 1);
  ASSERT_EQ(regions.live(1).size(), 1U);
  EXPECT_NEAR(regions.live(1).front()->box.x, was.x + 6, 1.5);
  EXPECT_NEAR(regions.live(1).front()->box.y, was.y + 3, 1.5);
}

// Live, the full-frame pass's text arrives frames after the frame it was read in. Added with that frame, the
// region is followed through the frames kept since and holds the block where it is now; without a history
// it would hold what is now at the old box (here: the grey background, 48 px behind the block).
TEST(TextRegionTracker, LateTextIsFollowedToWhereItIsNow) {
  const TextRegionConfig config;
  TextRegionTracker regions(config);
  const auto at = [](int k) { return cv::Point(400 + 6 * k, 200 + 3 * k); };
  const cv::Mat then = frame_with_block(at(0));
  for (int k = 0; k <= 8; ++k) regions.update(frame_with_block(at(k)), k);
  const auto box = regions.add(then, 0, cv::Rect2f(420, 215, 80, 40), SignKind::kStaticSign);
  ASSERT_TRUE(box.has_value());
  const float margin = static_cast<float>(config.grow) * 40.0F;
  EXPECT_NEAR(box->box.x, 420 - margin + 48, 1.5);
  EXPECT_NEAR(box->box.y, 215 - margin + 24, 1.5);
  regions.update(frame_with_block(at(9)), 9);
  ASSERT_EQ(regions.live(9).size(), 1U);
  EXPECT_NEAR(regions.live(9).front()->box.x, box->box.x + 6, 1.5);

  // Text whose sign is gone from the frames since starts no region.
  TextRegionTracker lost(config);
  const cv::Mat empty(540, 960, CV_8UC3, cv::Scalar(90, 90, 90));
  for (int k = 0; k <= 8; ++k) lost.update(k < 3 ? frame_with_block(at(k)) : empty, k);
  EXPECT_FALSE(lost.add(then, 0, cv::Rect2f(420, 215, 80, 40), SignKind::kStaticSign).has_value());
}

// The full-frame pass reads a sign in one frame of ten: the sign was there in the frames before, and the
// region is followed back through them while it matches, to the first frame its sign was in view.
TEST(TextRegionTracker, TextIsFollowedBackToTheFramesItsSignWasInBefore) {
  const TextRegionConfig config;
  const auto at = [](int k) { return cv::Point(400 + 6 * k, 200 + 3 * k); };
  const cv::Mat empty(540, 960, CV_8UC3, cv::Scalar(90, 90, 90));
  for (const int appears : {0, 4}) {
    TextRegionTracker regions(config);
    for (int k = 0; k <= 10; ++k) regions.update(k < appears ? empty : frame_with_block(at(k)), k);
    const auto region = regions.add(frame_with_block(at(10)), 10, cv::Rect2f(420 + 60, 215 + 30, 80, 40),
                                    SignKind::kStaticSign);
    ASSERT_TRUE(region.has_value());
    EXPECT_EQ(region->seen_since, appears);
  }
  // Without the frames kept, it was seen since it was read.
  TextRegionConfig keeps_none;
  keeps_none.history_frames = 0;
  TextRegionTracker none(keeps_none);
  const auto region =
      none.add(frame_with_block(at(10)), 10, cv::Rect2f(480, 245, 80, 40), SignKind::kStaticSign);
  ASSERT_TRUE(region.has_value());
  EXPECT_EQ(region->seen_since, 10);
}

// A region that has come to hold a sign face tracked on its own is dropped; one that is about the face, or
// only overlaps it, is kept.
TEST(TextRegionTracker, DropsARegionHoldingASignFaceWithRoomToSpare) {
  const cv::Mat frame = frame_with_block({400, 200});
  const auto make = [&](TextRegionTracker& regions) {
    const auto region = regions.add(frame, 0, cv::Rect2f(420, 215, 80, 40), SignKind::kStaticSign);
    EXPECT_TRUE(region.has_value());
    return region ? region->box : cv::Rect2f();
  };
  {
    TextRegionTracker regions;
    const cv::Rect2f r = make(regions);
    regions.drop_holding({cv::Rect2f(r.x + 10, r.y + 5, 0.3F * r.width, 0.6F * r.height)});
    EXPECT_TRUE(regions.regions().empty());
  }
  {
    TextRegionTracker regions;
    const cv::Rect2f r = make(regions);
    regions.drop_holding({cv::Rect2f(r.x + 2, r.y + 2, r.width - 4, r.height - 4)});  // the region's own face
    EXPECT_EQ(regions.regions().size(), 1U);
  }
  {
    TextRegionTracker regions;
    const cv::Rect2f r = make(regions);
    // A small face mostly above the region (the sign left it): not held.
    regions.drop_holding({cv::Rect2f(r.x + 10, r.y - 0.4F * r.height, 0.3F * r.width, 0.6F * r.height)});
    EXPECT_EQ(regions.regions().size(), 1U);
  }
}

// A message board's region is the board's own face: a small "sign" inside it is a false box on its lit
// text, and the board is still followed. The same face inside a sign's region ends that region.
TEST(TextRegionTracker, KeepsABoardRegionHoldingASmallFace) {
  const cv::Mat frame = frame_with_block({400, 200});
  for (const SignKind kind : {SignKind::kMessageBoard, SignKind::kStaticSign}) {
    TextRegionTracker regions;
    const auto region = regions.add(frame, 0, cv::Rect2f(420, 215, 80, 40), kind);
    ASSERT_TRUE(region.has_value());
    const cv::Rect2f& r = region->box;
    regions.drop_holding(
        {cv::Rect2f(r.x + 0.6F * r.width, r.y + 0.4F * r.height, 0.15F * r.width, 0.25F * r.height)});
    EXPECT_EQ(regions.regions().size(), kind == SignKind::kMessageBoard ? 1U : 0U);
  }
}

}  // namespace
}  // namespace workzone
