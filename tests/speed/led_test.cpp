#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "speed/ocr_models.hpp"
#include "speed/render_clip.hpp"
#include "workzone/speed/led_reconstruct.hpp"
#include "workzone/speed/ocr.hpp"
#include "workzone/speed/sign_reader.hpp"
#include "workzone/speed/speed_config.hpp"
#include "workzone/speed/speed_reader.hpp"

namespace workzone {
namespace {

// The installed OCR models on one runtime (callers skip with REQUIRE_MODELS first).
struct LoadedModels {
  std::shared_ptr<InferenceRuntime> runtime;
  std::optional<Ocr> ocr;
  std::string error;
};

LoadedModels load_models() {
  LoadedModels m;
  auto runtime = InferenceRuntime::create();
  if (!runtime) return {nullptr, std::nullopt, runtime.error().message};
  m.runtime = *runtime;
  auto ocr = Ocr::load(m.runtime, OcrConfig{});
  if (!ocr) return {m.runtime, std::nullopt, ocr.error().message};
  m.ocr.emplace(std::move(*ocr));
  return m;
}

// Amber dot-matrix text: every lit pixel of a small Hershey bitmap becomes an LED dot.
cv::Mat led_board(const std::string& text, cv::Scalar led = {0, 170, 255}, cv::Scalar black = {15, 15, 15}) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_PLAIN, 1.0, 1, &base);
  cv::Mat bitmap = cv::Mat::zeros(size.height + base + 4, size.width + 4, CV_8U);
  cv::putText(bitmap, text, cv::Point(2, size.height + 2), cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(255), 1);
  const int pitch = 6;
  cv::Mat board(bitmap.rows * pitch + 24, bitmap.cols * pitch + 24, CV_8UC3, black);
  for (int y = 0; y < bitmap.rows; ++y)
    for (int x = 0; x < bitmap.cols; ++x)
      if (bitmap.at<uchar>(y, x) > 0)
        cv::circle(board, cv::Point(12 + x * pitch + pitch / 2, 12 + y * pitch + pitch / 2), 2, led,
                   cv::FILLED, cv::LINE_AA);
  return board;
}

// PWM + rolling shutter: the LEDs are off for a band of rows whose phase moves from frame to frame; the
// camera also jitters by a few pixels.
std::vector<cv::Mat> flicker_frames(const cv::Mat& board, int n, std::mt19937& rng) {
  std::vector<cv::Mat> frames;
  std::uniform_real_distribution<double> phase(0.0, 1.0);
  std::uniform_int_distribution<int> jitter(-3, 3);
  const double period = board.rows * 0.6;
  for (int i = 0; i < n; ++i) {
    cv::Mat f = board.clone();
    const double p = phase(rng) * period;
    for (int y = 0; y < f.rows; ++y) {
      const double t = std::fmod(y + p, period) / period;
      if (t < 0.45) f.row(y).setTo(cv::Scalar(15, 15, 15));  // LEDs off during these rows' exposure
    }
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, jitter(rng), 0, 1, jitter(rng));
    cv::warpAffine(f, f, m, f.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    frames.push_back(f);
  }
  return frames;
}

std::string compact(const std::string& s) {
  std::string out;
  for (char c : s)
    if (c != ' ') out += c;
  return out;
}

TEST(Led, MaxPoolingRestoresDarkRows) {
  const cv::Mat board = led_board("45");
  std::mt19937 rng(3);
  const auto frames = flicker_frames(board, 5, rng);
  const cv::Mat pooled = pool_crops(align_crops(frames), LedPooling::kMax);
  auto lit = [](const cv::Mat& m) {
    cv::Mat channels[3];
    cv::split(m, channels);
    return cv::countNonZero(channels[2] > 100);
  };
  EXPECT_GT(lit(pooled), lit(frames[2]) * 3 / 2) << "max pooling should relight the rows dark in one frame";
}

TEST(Led, CharacterVote) {
  std::vector<DecodedText> reads = {{"SPEED LIMIT 45", std::vector<float>(14, 0.9F), 0.9F},
                                    {"SPEED LIMIT 46", std::vector<float>(14, 0.6F), 0.6F},
                                    {"SPFED LIMIT 45", std::vector<float>(14, 0.7F), 0.7F},
                                    {"SPEEDLIMIT45", std::vector<float>(12, 0.9F), 0.9F}};
  EXPECT_EQ(vote_characters(reads).text, "SPEED LIMIT 45");
  EXPECT_TRUE(vote_characters({}).text.empty());
}

// A two-line board in a crop with daylight scenery around it: the lines are found from their lit dot rows
// within the dark panel and read one by one.
TEST(Led, BoardLinesAreReadOneByOne) {
  REQUIRE_MODELS();
  auto models = load_models();
  ASSERT_TRUE(models.ocr) << models.error;
  SignReader reader(*models.ocr, OcrConfig{});
  const auto board_crop = [](const std::string& top, const std::string& bottom) {
    cv::Mat a = led_board(top), b = led_board(bottom);
    cv::Mat panel(a.rows + b.rows, std::max(a.cols, b.cols), CV_8UC3, cv::Scalar(15, 15, 15));
    a.copyTo(panel(cv::Rect((panel.cols - a.cols) / 2, 0, a.cols, a.rows)));
    b.copyTo(panel(cv::Rect((panel.cols - b.cols) / 2, a.rows, b.cols, b.rows)));
    cv::Mat crop(panel.rows + 40, panel.cols + 40, CV_8UC3, cv::Scalar(235, 215, 190));  // sky
    panel.copyTo(crop(cv::Rect(20, 20, panel.cols, panel.rows)));
    return crop;
  };
  auto legend = reader.read_led_board(board_crop("SPEED", "LIMIT"));
  ASSERT_TRUE(legend) << legend.error().message;
  ASSERT_TRUE(legend->has_value());
  ASSERT_EQ((*legend)->lines.size(), 2U) << (*legend)->text;
  EXPECT_EQ(compact((*legend)->text), "SPEEDLIMIT");
  EXPECT_TRUE((*legend)->parsed.limit_phrase);
  EXPECT_LT((*legend)->lines[0].box.bounds().y, (*legend)->lines[1].box.bounds().y);

  auto value = reader.read_led_board(board_crop("45", "MPH"));
  ASSERT_TRUE(value && value->has_value());
  EXPECT_EQ((*value)->parsed.value_mph, 45) << (*value)->text;

  // A crop with no dark panel (a white sign) is no board.
  auto none = reader.read_led_board(cv::Mat(80, 120, CV_8UC3, cv::Scalar(240, 240, 240)));
  ASSERT_TRUE(none);
  EXPECT_FALSE(none->has_value());
}

// Single-frame reads of a generated board's crops (its truth box with the stage's margin) in the frames where
// it is min_px to max_px tall: read = the phase shown (its value or SPEED LIMIT), wrong = another value.
struct BoardReads {
  int frames = 0, read = 0, wrong = 0;
};

void read_board_frames(SignReader& reader, const Clip& clip, float min_px, float max_px, BoardReads& out) {
  ASSERT_FALSE(clip.sign.is_null());
  const int value = clip.sign["value_mph"].get<int>();
  const std::int64_t first =
      clip.sign["last_frame"].get<std::int64_t>() + 1 - static_cast<std::int64_t>(clip.frames.size());
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    const cv::Rect2f box = truth_box(clip.sign, first + static_cast<std::int64_t>(i));
    if (box.height < min_px || box.height >= max_px) continue;
    auto r = reader.read_led_board(clip.frames[i](crop_rect(box, clip.frames[i].size())).clone());
    ASSERT_TRUE(r) << r.error().message;
    ++out.frames;
    if (!r->has_value()) continue;
    const SpeedText& p = (*r)->parsed;
    out.read += p.value_mph == value || p.limit_phrase;
    out.wrong += p.value_mph && *p.value_mph != value;
  }
}

// A distant board: at 28-50 px, blur and compression fill the gap between its two lines, which then form one
// run of lit rows as tall as both, and the recogniser takes that block for one CJK glyph ("25 MPH" read as
// "福"). The run is split at its faintest row. Generated dev boards (seed 11's four), single frames: read
// (their value or SPEED LIMIT) in 44 -> 51 of their 85 frames at 28-50 px, no wrong value either way.
TEST(Led, SmallBoardsMergedLinesAreSplit) {
  REQUIRE_MODELS();
  auto models = load_models();
  ASSERT_TRUE(models.ocr) << models.error;
  SignReader reader(*models.ocr, OcrConfig{});
  BoardReads reads;
  for (const int nth : {0, 1, 2, 3}) {
    ASSERT_NO_FATAL_FAILURE(
        read_board_frames(reader, render_clip("speed-board", 11, "message_board", 40, nth), 28, 50, reads));
  }
  std::cout << "read " << reads.read << " of " << reads.frames << " frames, " << reads.wrong
            << " wrong values\n";
  ASSERT_GE(reads.frames, 80);
  EXPECT_GE(reads.read, 49);
  EXPECT_EQ(reads.wrong, 0);
}

// At night the scenery around a board is as dark as its panel and joins it, and lit windows or sky at the
// face's edge outshine its dim amber dots: the threshold taken from them left no dot lit. Dev night drives
// (speed-degraded seeds 5-58), frames 40-79 px tall: 50 -> 67 of 102 read, 2 -> 1 wrong values.
TEST(Led, NightBoardsDimDotsAreFoundBesideBrightScenery) {
  REQUIRE_MODELS();
  auto models = load_models();
  ASSERT_TRUE(models.ocr) << models.error;
  SignReader reader(*models.ocr, OcrConfig{});
  BoardReads reads;
  for (const std::uint32_t seed : {5U, 13U, 21U, 33U, 41U, 58U}) {
    const synth::RenderConfig night = synth::speed_render_preset("speed-degraded", seed);
    ASSERT_GT(night.night, 0.5) << "seed " << seed;
    ASSERT_NO_FATAL_FAILURE(read_board_frames(
        reader, render_clip("speed-degraded", seed, "message_board", 30, 0, night), 40, 80, reads));
  }
  std::cout << "read " << reads.read << " of " << reads.frames << " frames, " << reads.wrong
            << " wrong values\n";
  ASSERT_GE(reads.frames, 100);
  EXPECT_GE(reads.read, 63);
  EXPECT_LE(reads.wrong, 1);
}

// At night a board's amber dots are dimmer (grey ~70) than the sky a crop holds beside its mast (~140): the
// lines are the lit dots inside the panel, not the strips of sky its bounding box also covers.
TEST(Led, NightBoardLinesAreItsLitDotsNotTheSkyAroundIt) {
  REQUIRE_MODELS();
  auto models = load_models();
  ASSERT_TRUE(models.ocr) << models.error;
  SignReader reader(*models.ocr, OcrConfig{});
  const cv::Scalar amber(0, 60, 110), black(7, 7, 7);
  const cv::Mat top = led_board("SPEED", amber, black), bottom = led_board("LIMIT", amber, black);
  cv::Mat panel(top.rows + bottom.rows, std::max(top.cols, bottom.cols), CV_8UC3, black);
  top.copyTo(panel(cv::Rect((panel.cols - top.cols) / 2, 0, top.cols, top.rows)));
  bottom.copyTo(panel(cv::Rect((panel.cols - bottom.cols) / 2, top.rows, bottom.cols, bottom.rows)));
  const int mast = panel.rows / 2;
  cv::Mat crop(panel.rows + mast + 20, panel.cols + 40, CV_8UC3, cv::Scalar(150, 140, 130));  // lit night sky
  panel.copyTo(crop(cv::Rect(20, 10, panel.cols, panel.rows)));
  crop(cv::Rect(20 + panel.cols / 2 - panel.cols / 10, 10 + panel.rows, panel.cols / 5, mast)).setTo(black);

  auto legend = reader.read_led_board(crop);
  ASSERT_TRUE(legend) << legend.error().message;
  ASSERT_TRUE(legend->has_value());
  ASSERT_EQ((*legend)->lines.size(), 2U) << (*legend)->text;
  EXPECT_EQ(compact((*legend)->text), "SPEEDLIMIT");
  EXPECT_TRUE((*legend)->parsed.limit_phrase);
}

// Measures which reconstruction reads banded LED text best; prints the table used to choose the default.
TEST(Led, ReconstructionComparison) {
  REQUIRE_MODELS();
  auto runtime = InferenceRuntime::create();
  ASSERT_TRUE(runtime);
  auto rec = TextRecognizer::load(*runtime, OcrConfig{});
  ASSERT_TRUE(rec) << rec.error().message;
  const std::vector<std::string> texts = {"SPEED LIMIT 45", "SPEED LIMIT 35", "45 MPH", "SPEED LIMIT 55"};
  std::mt19937 rng(11);
  int trials = 0, single = 0, median = 0, maximum = 0, vote = 0;
  for (int round = 0; round < 5; ++round) {
    for (const auto& text : texts) {
      const auto frames = flicker_frames(led_board(text), 5, rng);
      const std::string want = compact(text);
      ++trials;
      std::vector<DecodedText> reads;
      for (const auto& f : frames) {
        auto r = rec->recognize(f);
        ASSERT_TRUE(r);
        reads.push_back(*r);
      }
      single += compact(reads[2].text) == want;
      vote += compact(vote_characters(reads).text) == want;
      const auto aligned = align_crops(frames);
      auto med = rec->recognize(pool_crops(aligned, LedPooling::kMedian));
      auto mx = rec->recognize(pool_crops(aligned, LedPooling::kMax));
      ASSERT_TRUE(med && mx);
      median += compact(med->text) == want;
      maximum += compact(mx->text) == want;
    }
  }
  std::cout << "LED reconstruction, exact reads of " << trials << " banded 5-frame sequences: single "
            << single << ", median " << median << ", max " << maximum << ", char-vote " << vote << "\n";
  EXPECT_GE(maximum, single);
}

struct DigitalReads {
  int frames = 0, legends = 0, values = 0, wrong = 0;
  int sure_wrong = 0;  // wrong values as sure as a reading must be to confirm a limit
};

/// Single-frame read_digital_sign of the second digital sign of generated drive `seed`, on the crop a
/// proposal gives (the face with a margin, `below` of its height under it), in the frames where the sign is
/// [min_h, max_h] px tall.
DigitalReads read_digital_frames(std::uint32_t seed, float min_h, float max_h,
                                 const synth::RenderConfig& render = {}, float below = 0.05F) {
  DigitalReads n;
  const Clip clip = render_clip("speed-digital", seed, "digital_sign", 40, 1, render);
  EXPECT_FALSE(clip.sign.is_null());
  auto models = load_models();
  EXPECT_TRUE(models.ocr) << models.error;
  if (clip.sign.is_null() || !models.ocr) return n;
  SignReader reader(*models.ocr, OcrConfig{});
  const int value = clip.sign["value_mph"].get<int>();
  const std::int64_t first =
      clip.sign["last_frame"].get<std::int64_t>() - static_cast<std::int64_t>(clip.frames.size()) + 1;
  for (const auto& b : clip.sign["boxes"]) {
    const std::int64_t k = b[0].get<std::int64_t>() - first;
    const cv::Rect2f t(b[1].get<float>(), b[2].get<float>(), b[3].get<float>(), b[4].get<float>());
    if (k < 0 || k >= static_cast<std::int64_t>(clip.frames.size()) || t.height < min_h || t.height > max_h)
      continue;
    const cv::Mat& frame = clip.frames[static_cast<std::size_t>(k)];
    const cv::Rect crop = cv::Rect(cv::Rect2f(t.x - 0.1F * t.width, t.y - 0.05F * t.height, 1.2F * t.width,
                                              (1.05F + below) * t.height)) &
                          cv::Rect(0, 0, frame.cols, frame.rows);
    if (static_cast<float>(crop.height) < 0.9F * t.height) continue;  // leaving the frame
    ++n.frames;
    auto r = reader.read_digital_sign(frame(crop));
    EXPECT_TRUE(r) << r.error().message;
    if (!r || !r->has_value()) continue;
    const SpeedText& p = (*r)->parsed;
    n.legends += p.limit_phrase;
    if (p.value_mph && *p.value_mph == value)
      ++n.values;
    else if (p.value_mph && *p.value_mph >= 10)
      ++n.wrong, n.sure_wrong += p.value_confidence >= SpeedConfirmConfig{}.confident_reading;
  }
  return n;
}

// A digital sign with white LEDs (generated drive, seed 12): a row of lit white dots looks like face, and a
// rolling-shutter band leaves some panel rows dark and others lit, so the panel is found across such gaps
// and the legend lines between blank face rows above it. Single frames, no pooling.
TEST(Led, WhiteLedDigitalSignLegendAndPanelAreFound) {
  REQUIRE_MODELS();
  const DigitalReads n = read_digital_frames(12, 45, 90);
  ASSERT_GE(n.frames, 10);
  EXPECT_GE(n.legends, n.frames / 2) << n.legends << " legends in " << n.frames << " frames";
  EXPECT_GE(n.values, n.frames / 2) << n.values << " correct values in " << n.frames << " frames";
  EXPECT_EQ(n.wrong, 0);
}

// Close up (90-150 px) the legend's strokes cross only a fifth of a row: the rows of SPEED must not count as
// blank face, or no legend line is long enough to be read.
TEST(Led, LargeDigitalSignLegendIsRead) {
  REQUIRE_MODELS();
  const DigitalReads n = read_digital_frames(13, 90, 150);
  ASSERT_GE(n.frames, 3);
  EXPECT_GE(n.legends, n.frames - 1) << n.legends << " legends in " << n.frames << " frames";
  EXPECT_EQ(n.wrong, 0);
}

// At night the face is grey and the legend's strokes fill half a row with dark, like the panel; the post
// and grass below are as dark as the panel too, and a proposal's box often reaches over them (unseen night
// drive 800: 30 px below a sign 139 px tall). Both once joined the panel, and no layout was found.
TEST(Led, DigitalSignAtNightWithItsPostInTheCropIsRead) {
  REQUIRE_MODELS();
  for (const std::uint32_t seed : {11U, 13U}) {
    const DigitalReads n = read_digital_frames(seed, 60, 150, kNight, 0.2F);
    std::cout << "seed " << seed << ": " << n.frames << " frames, " << n.legends << " legends, " << n.values
              << " values, " << n.wrong << " wrong (" << n.sure_wrong << " sure)\n";
    ASSERT_GE(n.frames, 8);
    EXPECT_GE(n.values, n.frames / 2)
        << "seed " << seed << ": " << n.values << " correct values in " << n.frames;
    // Seed 13 reads one "75" at value confidence 0.13: a vote no limit can be confirmed on alone.
    EXPECT_LE(n.wrong, 1);
    EXPECT_EQ(n.sure_wrong, 0);
  }
}

}  // namespace
}  // namespace workzone
