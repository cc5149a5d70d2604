#include <utility>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "render_clip.hpp"
#include "workzone/core/types.hpp"
#include "workzone/speed/led_panels.hpp"
#include "workzone/speed/white_signs.hpp"

namespace workzone {
namespace {

/// Of the frames of `clip` in which its sign is min_h-max_h px tall, how many `proposes(frame, truth box)`.
struct FrameCount {
  int frames = 0;
  int found = 0;
};

template <typename Proposes>
FrameCount frames_proposed(const Clip& clip, int max_frames, float min_h, float max_h, Proposes proposes) {
  FrameCount n;
  const std::int64_t first = clip.sign["last_frame"].get<std::int64_t>() - (max_frames - 1);
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    const cv::Rect2f truth = truth_box(clip.sign, first + static_cast<std::int64_t>(i));
    if (truth.height < min_h || truth.height > max_h) continue;
    ++n.frames;
    n.found += proposes(clip.frames[i], truth) ? 1 : 0;
  }
  return n;
}

bool proposed_as_digital_sign(const cv::Mat& frame, const cv::Rect2f& truth) {
  for (const LedPanel& p : led_panel_proposals(frame))
    if (p.digital && box_iou(p.box, truth) >= 0.3) return true;
  return false;
}

bool proposed_as_white_sign(const cv::Mat& frame, const cv::Rect2f& truth) {
  for (const cv::Rect2f& box : white_sign_proposals(frame))
    if (box_iou(box, truth) >= 0.3) return true;
  return false;
}

/// The frames of speed-digital seed 11's first digital sign, rendered with `render`, in which it is
/// min_h-max_h px tall and proposed as a digital sign.
FrameCount digital_sign_11_proposed(const synth::RenderConfig& render, float min_h, float max_h) {
  const Clip clip = render_clip("speed-digital", 11, "digital_sign", 60, 0, render);
  EXPECT_FALSE(clip.sign.is_null());
  if (clip.sign.is_null()) return {};
  return frames_proposed(clip, 60, min_h, max_h, proposed_as_digital_sign);
}

// While a digital sign is 40-70 px tall, the frames in which it is legible, its lit numerals fill most of
// the panel and the dark-panel search finds it in half the frames (7 of 14 here); the legend-over-panel
// search proposes it in most of them. Below ~35 px neither finds it reliably (not asserted).
TEST(LedPanels, ProposesLegibleDigitalSignsInMostFrames) {
  const Clip clip = render_clip("speed-digital", 7, "digital_sign", 60);
  ASSERT_FALSE(clip.sign.is_null());
  const FrameCount n = frames_proposed(clip, 60, 40, 70, proposed_as_digital_sign);
  ASSERT_GE(n.frames, 8);
  EXPECT_GE(n.found, n.frames * 3 / 4) << n.found << " of " << n.frames << " frames";
}

// Blurred (a dirty windscreen, defocus), the lit numerals and the unlit panel between them mix into greys
// that are neither dark nor lit, and below its legend the panel of a digital sign 20-90 px tall filled
// under 0.8 of its box: at 0.8 this sign was proposed in 3 of 50 frames, at 0.4 in 11.
TEST(LedPanels, BlurredDigitalSignIsProposedBelowItsLegend) {
  const FrameCount n =
      digital_sign_11_proposed({.noise_std = 5.0, .jpeg_quality = 60, .blur_sigma = 1.3}, 20, 90);
  ASSERT_GE(n.frames, 40);
  EXPECT_GE(n.found, 8) << n.found << " of " << n.frames << " frames";
}

// At night (the speed-degraded preset's gamma and noise) the scene is darker than the unlit panel's
// surroundings ever are by day: the panel joins the dark road and sky into one component, the legend band
// is V 100-180 around its text and the lit dots of a sign under 60 px V 45-100. With the white level of
// the frame (90 at night, its floor; 150 by day) and the lit level scaled with it, the legend-over-panel
// search proposes this sign in 14 of its 33 frames at 25-70 px (11 with the level at ~98); with the
// daylight levels in 0.
TEST(LedPanels, DigitalSignAtNightIsProposedBelowItsLegend) {
  const FrameCount n =
      digital_sign_11_proposed({.noise_std = 7.0, .jpeg_quality = 60, .night = 0.75}, 25, 70);
  ASSERT_GE(n.frames, 25);
  EXPECT_GE(n.found, 8) << n.found << " of " << n.frames << " frames";
}

// Rain, dusk and blur together (the speed-degraded preset's mixed condition) leave the frame half lit: its
// 99th percentile is still ~185 (wet road glints, lit LEDs) while the sign face is V 90-130 at half size.
// The white level at 0.55 of the way from the median to that percentile (~129) left the legend band dark;
// at 0.45 (~116) it is white again: 4 -> 8 of 33 frames.
TEST(LedPanels, DigitalSignInRainAtDuskIsProposedBelowItsLegend) {
  const FrameCount n = digital_sign_11_proposed(
      {.noise_std = 5.0, .jpeg_quality = 60, .blur_sigma = 1.0, .rain = 0.4, .night = 0.4}, 25, 70);
  ASSERT_GE(n.frames, 25);
  EXPECT_GE(n.found, 7) << n.found << " of " << n.frames << " frames";
}

bool board_proposed_at_iou(const cv::Mat& frame, const cv::Rect2f& truth, double min_iou) {
  for (const LedPanel& p : led_panel_proposals(frame))
    if (!p.digital && box_iou(p.box, truth) >= min_iou) return true;
  return false;
}

bool proposed_as_board(const cv::Mat& frame, const cv::Rect2f& truth) {
  return board_proposed_at_iou(frame, truth, 0.3);
}

// At night (the speed-degraded preset's night and rain-at-dusk conditions) a board's unlit panel, the
// trees behind it and its trailer are all dark, and the daylight search saw one component of them. The
// panel is the darkest (V 3-12 against foliage at 20-50), and a second search below half the frame's
// median finds it: of this board's 34 frames at 28-90 px, at night 0 -> 11, in rain at dusk 4 -> 34.
TEST(LedPanels, BoardAtNightIsProposed) {
  for (const auto& [render, at_least] : {std::pair{kNight, 8}, std::pair{kRainAtDusk, 25}}) {
    const Clip clip = render_clip("speed-board", 11, "message_board", 40, 0, render);
    ASSERT_FALSE(clip.sign.is_null());
    const FrameCount n = frames_proposed(clip, 40, 28, 90, proposed_as_board);
    ASSERT_GE(n.frames, 30);
    EXPECT_GE(n.found, at_least) << "night " << render.night << ": " << n.found << " of " << n.frames;
  }
}

// The trailer under a night board, its posts and the dark scenery around it are as black as its panel, and
// closed over the lit text they were one component: the board was proposed 2-3 times as tall as it was,
// and read lines that were not its own. Its box is cut to the rows and columns that are mostly black: of
// this board's 34 frames at 28-90 px, proposed at IoU 0.6 with its face at night in 0 -> 16, in rain at
// dusk (where the daylight search finds it) in 32 either way.
TEST(LedPanels, BoardAtNightIsProposedAtItsOwnSize) {
  for (const auto& [render, at_least] : {std::pair{kNight, 14}, std::pair{kRainAtDusk, 30}}) {
    const Clip clip = render_clip("speed-board", 11, "message_board", 40, 0, render);
    ASSERT_FALSE(clip.sign.is_null());
    const FrameCount n = frames_proposed(clip, 40, 28, 90, [](const cv::Mat& frame, const cv::Rect2f& truth) {
      return board_proposed_at_iou(frame, truth, 0.6);
    });
    ASSERT_GE(n.frames, 30);
    EXPECT_GE(n.found, at_least) << "night " << render.night << ": " << n.found << " of " << n.frames;
  }
}

// Not only at night: in rain at dusk the grey buildings and sky behind a board's legs and trailer pass for
// its lit text, and the first search proposed the board with its trailer and a pole beside it. Its box is
// cut to its black rows and columns there too: of this board's 33 frames at 28-90 px, proposed at IoU 0.6
// with its face in 17 -> 28.
TEST(LedPanels, BoardInRainAtDuskIsProposedAtItsOwnSize) {
  const synth::RenderConfig render = synth::speed_render_preset("speed-degraded", 17);
  ASSERT_EQ(synth::render_condition(render), "rain+night+blur");
  const Clip clip = render_clip("speed-degraded", 17, "message_board", 40, 0, render);
  ASSERT_FALSE(clip.sign.is_null());
  const FrameCount n = frames_proposed(clip, 40, 28, 90, [](const cv::Mat& frame, const cv::Rect2f& truth) {
    return board_proposed_at_iou(frame, truth, 0.6);
  });
  ASSERT_GE(n.frames, 30);
  EXPECT_GE(n.found, 26) << n.found << " of " << n.frames;
}

// A board in front of a white building: the facade right above its panel is white, as a digital sign's
// legend is above its panel, but a board's face is twice as wide as tall. Taken for a digital sign it was
// proposed with the facade, 1.75 times its height (unseen mixed seed 745), and read as one.
TEST(LedPanels, BoardInFrontOfAWhiteBuildingIsABoard) {
  cv::Mat frame(540, 960, CV_8UC3, cv::Scalar(230, 190, 140));
  cv::rectangle(frame, cv::Rect(0, 300, 960, 240), cv::Scalar(60, 140, 60), cv::FILLED);
  cv::rectangle(frame, cv::Rect(480, 100, 360, 200), cv::Scalar(222, 222, 218), cv::FILLED);
  for (int y = 112; y < 290; y += 30)
    for (int x = 492; x < 830; x += 30)
      cv::rectangle(frame, cv::Rect(x, y, 14, 16), cv::Scalar(110, 80, 60), cv::FILLED);
  const cv::Rect board(560, 170, 122, 59);
  cv::rectangle(frame, board, cv::Scalar(40, 40, 40), cv::FILLED);
  cv::rectangle(frame, cv::Rect(562, 172, 118, 55), cv::Scalar(0, 0, 0), cv::FILLED);
  const cv::Scalar amber(0, 170, 255);
  cv::putText(frame, "70", {605, 193}, cv::FONT_HERSHEY_PLAIN, 1.2, amber, 2);
  cv::putText(frame, "MPH", {595, 218}, cv::FONT_HERSHEY_PLAIN, 1.2, amber, 2);
  cv::GaussianBlur(frame, frame, {3, 3}, 0);
  const auto proposals = led_panel_proposals(frame);
  ASSERT_EQ(proposals.size(), 1U);
  EXPECT_FALSE(proposals[0].digital);
  EXPECT_GT(box_iou(proposals[0].box, cv::Rect2f(board)), 0.9);
}

// An R2-1 is a white SPEED LIMIT band over black numerals on white: the legend-over-panel search must not
// take its numerals for an LED panel (the sign would then need an LED reading to give its limit).
TEST(LedPanels, StaticSpeedLimitSignIsNoDigitalSign) {
  const Clip clip = render_clip("speed-static", 7, "r2_1", 60);
  ASSERT_FALSE(clip.sign.is_null());
  const std::int64_t first = clip.sign["last_frame"].get<std::int64_t>() - 59;
  int frames = 0;
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    const cv::Rect2f truth = truth_box(clip.sign, first + static_cast<std::int64_t>(i));
    if (truth.height < 20) continue;
    ++frames;
    for (const LedPanel& p : led_panel_proposals(clip.frames[i]))
      EXPECT_LT(box_iou(p.box, truth), 0.2) << "frame " << first + static_cast<std::int64_t>(i);
  }
  EXPECT_GE(frames, 10);
}

// The cue detector rarely proposes an R2-1 while it is 20-60 px tall (5 of its 29 frames at 20-45 px on the
// encoded drive); the white-sign search proposes it in more than half of them (19 of 35 measured; 15 while
// the dark numerals of a 45-60 px sign still made it look like a digital sign's LED panel).
TEST(WhiteSigns, ProposesSmallSpeedLimitSigns) {
  const Clip clip = render_clip("speed-static", 7, "r2_1", 60);
  ASSERT_FALSE(clip.sign.is_null());
  const FrameCount n = frames_proposed(clip, 60, 20, 60, proposed_as_white_sign);
  ASSERT_GE(n.frames, 30);
  EXPECT_GE(n.found, n.frames / 2) << n.found << " of " << n.frames << " frames";
}

// A small R2-1 (32 x 42 px) drawn over a sky and a ground colour, lens-blurred; whether the white-sign search
// proposes it.
bool small_sign_proposed(const cv::Scalar& sky, const cv::Scalar& ground, const cv::Scalar& face,
                         const cv::Scalar& border) {
  cv::Mat frame(540, 960, CV_8UC3, sky);
  cv::rectangle(frame, cv::Rect(0, 300, 960, 240), ground, cv::FILLED);
  const cv::Rect sign(600, 150, 32, 42);
  cv::rectangle(frame, sign, face, cv::FILLED);
  cv::rectangle(frame, sign, border, 1);
  const cv::Scalar ink(20, 20, 20);
  cv::putText(frame, "SPEED", {603, 160}, cv::FONT_HERSHEY_PLAIN, 0.5, ink, 1);
  cv::putText(frame, "LIMIT", {604, 169}, cv::FONT_HERSHEY_PLAIN, 0.5, ink, 1);
  cv::putText(frame, "55", {604, 186}, cv::FONT_HERSHEY_PLAIN, 1.1, ink, 2);
  cv::GaussianBlur(frame, frame, {3, 3}, 0);
  for (const cv::Rect2f& box : white_sign_proposals(frame))
    if (box_iou(box, cv::Rect2f(sign)) >= 0.5) return true;
  return false;
}

// A pale sky near the horizon is bright and barely saturated (S 50-65 of 255): counted as sign-face white it
// joins a small R2-1 in front of it into one sky-sized component, and the sign is never proposed. The
// sign's thin grey border blurs into the sky at half size.
TEST(WhiteSigns, SignInFrontOfPaleSkyIsProposed) {
  EXPECT_TRUE(small_sign_proposed(cv::Scalar(229, 208, 180), cv::Scalar(60, 140, 60),  // sky S 55, V 229
                                  cv::Scalar(240, 240, 240), cv::Scalar(90, 90, 90)));
}

// At night a face lit by headlights is the brightest thing around but well below daylight white (V 165-180
// on a generated night drive); "white" is relative to the frame's brightest percent.
TEST(WhiteSigns, HeadlitSignAtNightIsProposed) {
  EXPECT_TRUE(small_sign_proposed(cv::Scalar(40, 25, 20), cv::Scalar(25, 30, 25), cv::Scalar(150, 152, 150),
                                  cv::Scalar(20, 20, 20)));
}

// By day the cue detector proposes an R2-1 once it is over ~60 px tall; at night it sees a grey rectangle
// on black and proposes it rarely, so the white-sign search must not stop at the detector's size. On this
// night drive (speed-degraded seed 13) the sign is 60-133 px tall in its last 10 frames (1/3 s): with a
// 60 px limit it was proposed in 2 of them (at the limit) and its track ended short of the 15 frames a
// limit needs; with 150 px in 9.
TEST(WhiteSigns, LargeSignAtNightIsProposed) {
  const synth::RenderConfig night = synth::speed_render_preset("speed-degraded", 13);
  ASSERT_EQ(synth::render_condition(night), "night");
  const Clip clip = render_clip("speed-degraded", 13, "r2_1", 60, 0, night);
  ASSERT_FALSE(clip.sign.is_null());
  const FrameCount n = frames_proposed(clip, 60, 60, 150, proposed_as_white_sign);
  ASSERT_GE(n.frames, 8);
  EXPECT_GE(n.found, n.frames / 2) << n.found << " of " << n.frames << " frames";
}

// A dark car seen from behind with its tail lights on is a dark, unsaturated rectangle with bright dots: it
// must not become a message-board candidate (it sat in front of the camera for whole drives, read as a
// board in every OCR pass).
TEST(LedPanels, CarWithTailLightsIsNoBoard) {
  cv::Mat frame(540, 960, CV_8UC3, cv::Scalar(110, 110, 110));
  const cv::Rect car(460, 220, 40, 30);
  cv::rectangle(frame, car, cv::Scalar(30, 30, 32), cv::FILLED);
  cv::rectangle(frame, cv::Rect(463, 228, 7, 5), cv::Scalar(40, 40, 230), cv::FILLED);
  cv::rectangle(frame, cv::Rect(490, 228, 7, 5), cv::Scalar(40, 40, 230), cv::FILLED);
  EXPECT_TRUE(led_panel_proposals(frame).empty());

  // The same dark face with amber dots is a board.
  cv::rectangle(frame, cv::Rect(463, 228, 7, 5), cv::Scalar(0, 170, 255), cv::FILLED);
  cv::rectangle(frame, cv::Rect(490, 228, 7, 5), cv::Scalar(0, 170, 255), cv::FILLED);
  const auto boards = led_panel_proposals(frame);
  ASSERT_EQ(boards.size(), 1U);
  EXPECT_FALSE(boards[0].digital);
  EXPECT_GT(box_iou(boards[0].box, cv::Rect2f(car)), 0.6);
}

}  // namespace
}  // namespace workzone
