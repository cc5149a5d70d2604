// The speed stage: candidate selection, the SpeedReader's two modes, and SpeedStage end to end on frames
// rendered by the synthetic drive generator.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "speed/ocr_models.hpp"
#include "speed/render_clip.hpp"
#include "workzone/speed/speed_eval.hpp"
#include "workzone/speed/speed_reader.hpp"
#include "workzone/speed/speed_stage.hpp"
#include "workzone/synth/synth.hpp"

namespace workzone {
namespace {

TEST(SpeedCandidates, ClassesMapToSignKinds) {
  EXPECT_EQ(candidate_kind("Regulatory Sign"), SignKind::kR2_1);
  EXPECT_EQ(candidate_kind("Temporary Traffic Control Sign"), SignKind::kStaticSign);
  EXPECT_EQ(candidate_kind("Temporary Traffic Control Sign: left arrow"), SignKind::kStaticSign);
  EXPECT_EQ(candidate_kind("Temporary Traffic Control Message Board"), SignKind::kMessageBoard);
  EXPECT_EQ(candidate_kind("Arrow Board"), SignKind::kMessageBoard);
  EXPECT_FALSE(candidate_kind("Cone").has_value());
  EXPECT_FALSE(candidate_kind("Worker").has_value());
}

/// Frames (of the last 60) in which the first `kind` sign of `preset` seed 11, at least 20 px tall, boxed as
/// a regulatory sign, becomes a digital sign / stays an R2-1, in a low sun's glare.
std::pair<int, int> glared_sign_kinds(const char* preset, const char* kind) {
  const Clip clip =
      render_clip(preset, 11, kind, 60, 0, {.noise_std = 5.0, .jpeg_quality = 60, .glare = 0.8});
  std::pair<int, int> digital_r2_1{0, 0};
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    const auto f = clip.sign["last_frame"].get<std::int64_t>() -
                   static_cast<std::int64_t>(clip.frames.size()) + 1 + static_cast<std::int64_t>(i);
    for (const auto& b : clip.sign["boxes"]) {
      if (b[0].get<std::int64_t>() != f || b[4].get<float>() < 20.0F) continue;
      const cv::Rect2f box(b[1].get<float>(), b[2].get<float>(), b[3].get<float>(), b[4].get<float>());
      const auto c = speed_candidates({{"Regulatory Sign", 0.9F, box}}, clip.frames[i]);
      digital_r2_1.first += !c.empty() && c[0].kind == SignKind::kDigitalSign;
      digital_r2_1.second += !c.empty() && c[0].kind == SignKind::kR2_1;
    }
  }
  return digital_r2_1;
}

// Veiling glare lifts an unlit LED panel to grey 115-160 (dev degraded seed 22), over the fixed dark level
// of 70: the panel is dark against the region's own black instead. A glared R2-1's numerals are not.
TEST(SpeedCandidates, DigitalSignInGlareIsADigitalSign) {
  const auto [digital, r2_1] = glared_sign_kinds("speed-digital", "digital_sign");
  EXPECT_GE(digital, 3 * (digital + r2_1) / 4) << digital << " digital, " << r2_1 << " R2-1";
  const auto [static_digital, static_r2_1] = glared_sign_kinds("speed-static", "r2_1");
  EXPECT_EQ(static_digital, 0);
  EXPECT_GE(static_r2_1, 10);
}

/// Frames of the last 60 in which the face of the first `kind` sign of `preset` seed 11, at least 30 px tall
/// and in a low sun's glare, has estimate_text_colour `colour`; and how many frames were looked at.
std::pair<int, int> glared_text_colours(const char* preset, const char* kind, SignColour colour) {
  const Clip clip =
      render_clip(preset, 11, kind, 60, 0, {.noise_std = 5.0, .jpeg_quality = 60, .glare = 0.8});
  std::pair<int, int> hits_looked{0, 0};
  const auto first =
      clip.sign["last_frame"].get<std::int64_t>() - static_cast<std::int64_t>(clip.frames.size()) + 1;
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    const cv::Rect2f box = truth_box(clip.sign, first + static_cast<std::int64_t>(i));
    if (box.height < 30.0F) continue;
    // The text and a margin, as the full-frame pass's groups see it: the face without its housing.
    const cv::Rect inner = cv::Rect(cv::Rect2f(box.x + 0.12F * box.width, box.y + 0.15F * box.height,
                                               0.76F * box.width, 0.7F * box.height)) &
                           cv::Rect(0, 0, clip.frames[i].cols, clip.frames[i].rows);
    ++hits_looked.second;
    hits_looked.first += estimate_text_colour(clip.frames[i](inner)) == colour;
  }
  return hits_looked;
}

// Glare washes a board's dark face to a light grey, which the colour test calls white, and the board's text
// was read as a printed sign's; its lit text, the bright and tinted minority, makes it a board again. A
// glared R2-1's face is its bright majority, and a yellow plaque's is saturated.
TEST(SignColour, TextOnAGlaredBoardIsOnABoard) {
  const auto [board_dark, board_frames] =
      glared_text_colours("speed-board", "message_board", SignColour::kDark);
  EXPECT_GE(board_frames, 10);
  EXPECT_GE(board_dark, 3 * board_frames / 4) << board_dark << " of " << board_frames;
  const auto [r2_1_dark, r2_1_frames] = glared_text_colours("speed-static", "r2_1", SignColour::kDark);
  EXPECT_GE(r2_1_frames, 10);
  EXPECT_EQ(r2_1_dark, 0);
  const auto [plaque_dark, plaque_frames] =
      glared_text_colours("speed-mixed", "advisory_plaque", SignColour::kDark);
  EXPECT_GE(plaque_frames, 5);
  EXPECT_EQ(plaque_dark, 0);
}

TEST(SpeedCandidates, DarkLowerHalfMakesADigitalSign) {
  cv::Mat frame(200, 300, CV_8UC3, cv::Scalar(90, 120, 90));
  cv::rectangle(frame, cv::Rect(20, 20, 60, 90), cv::Scalar(245, 245, 245), cv::FILLED);  // printed R2-1
  cv::rectangle(frame, cv::Rect(150, 20, 60, 90), cv::Scalar(245, 245, 245), cv::FILLED);
  cv::rectangle(frame, cv::Rect(155, 65, 50, 40), cv::Scalar(15, 15, 15), cv::FILLED);  // LED panel
  const std::vector<Detection> dets = {{"Regulatory Sign", 0.9F, cv::Rect2f(20, 20, 60, 90)},
                                       {"Regulatory Sign", 0.9F, cv::Rect2f(150, 20, 60, 90)},
                                       {"Cone", 0.9F, cv::Rect2f(100, 150, 10, 20)},
                                       {"Arrow Board", 0.9F, cv::Rect2f(250, 150, 80, 40)}};
  const auto c = speed_candidates(dets, frame);
  ASSERT_EQ(c.size(), 3U);
  EXPECT_EQ(c[0].kind, SignKind::kR2_1);
  EXPECT_EQ(c[1].kind, SignKind::kDigitalSign);
  EXPECT_EQ(c[2].kind, SignKind::kMessageBoard);
  EXPECT_FLOAT_EQ(c[2].box.width, 50.0F) << "boxes are clipped to the frame";
}

// The detector's coasted box is where a sign was a frame or two ago, and its candidate says so.
TEST(SpeedCandidates, CoastedDetectionsStayMarked) {
  const cv::Mat frame(200, 300, CV_8UC3, cv::Scalar(90, 120, 90));
  const std::vector<Detection> dets = {{"Regulatory Sign", 0.9F, cv::Rect2f(20, 20, 60, 90), true},
                                       {"Regulatory Sign", 0.9F, cv::Rect2f(150, 20, 60, 90), false}};
  const auto c = speed_candidates(dets, frame);
  ASSERT_EQ(c.size(), 2U);
  EXPECT_TRUE(c[0].coasted);
  EXPECT_FALSE(c[1].coasted);
}

TEST(SpeedReader, MissingModelsAreAnError) {
  SpeedConfig config;
  config.ocr.model_dir = "/nonexistent/ppocr";
  auto runtime = InferenceRuntime::create();
  if (!runtime) GTEST_SKIP() << runtime.error().message;
  auto reader = SpeedReader::create(*runtime, config, SpeedReaderMode::kSync);
  ASSERT_FALSE(reader);
  EXPECT_NE(reader.error().message.find("/nonexistent/ppocr"), std::string::npos) << reader.error().message;
}

TEST(SpeedReader, SyncReadsEveryKthFrameDeterministically) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-static", 3, "r2_1", 30);
  ASSERT_EQ(clip.frames.size(), 30U);
  const int value = clip.sign["value_mph"].get<int>();
  std::vector<std::vector<std::pair<std::int64_t, std::optional<int>>>> runs;
  SpeedConfig config;
  config.sync_every = 5;
  config.min_candidate_px = 16.0;
  for (int run = 0; run < 2; ++run) {
    auto reader = make_reader(SpeedReaderMode::kSync, config);
    ASSERT_TRUE(reader);
    std::vector<std::pair<std::int64_t, std::optional<int>>> got;
    for (std::size_t i = 0; i < clip.frames.size(); ++i) {
      const auto& p = clip.perception[i];
      reader->submit(p.frame, p.time_sec, clip.frames[i], speed_candidates(p.detections, clip.frames[i]));
      for (const auto& r : reader->poll()) {
        EXPECT_EQ(r.frame, p.frame) << "sync readings come back for the frame just submitted";
        EXPECT_EQ((static_cast<std::int64_t>(i)) % 5, 0) << "read on every 5th submitted frame only";
        if (r.kind == SignKind::kR2_1) got.emplace_back(r.frame, r.reading.parsed.value_mph);
      }
    }
    EXPECT_EQ(reader->stats().submitted, 30);
    runs.push_back(got);
  }
  EXPECT_EQ(runs[0], runs[1]) << "sync mode is reproducible";
  int correct = 0;
  for (const auto& [frame, v] : runs[0]) {
    if (v) {
      EXPECT_EQ(*v, value) << "frame " << frame;
    }
    correct += v == value;
  }
  EXPECT_GE(correct, 4) << "the R2-1 is read on most of its 6 passes";
}

// A candidate marked skip_reading is left out of the pass, and counted as skipped; the others are read.
TEST(SpeedReader, ACandidateMarkedSkipReadingIsNotRead) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-static", 3, "r2_1", 30);
  const auto& p = clip.perception.back();
  std::vector<SpeedCandidate> candidates = speed_candidates(p.detections, clip.frames.back());
  ASSERT_FALSE(candidates.empty());
  SpeedConfig config;
  config.full_frame_every = 0;
  config.min_candidate_px = 16.0;
  const auto read = [&](const std::vector<SpeedCandidate>& c) {
    auto reader = make_reader(SpeedReaderMode::kSync, config);
    EXPECT_TRUE(reader);
    reader->submit(p.frame, p.time_sec, clip.frames.back(), c);
    std::vector<int> read_candidates;
    for (const auto& r : reader->poll()) read_candidates.push_back(r.candidate);
    return std::make_pair(read_candidates, reader->stats());
  };
  const auto [all, all_stats] = read(candidates);
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all_stats.crops_skipped, 0);
  const int skipped = all.front();
  candidates[static_cast<std::size_t>(skipped)].skip_reading = true;
  const auto [rest, rest_stats] = read(candidates);
  EXPECT_EQ(rest.size(), all.size() - 1);
  EXPECT_EQ(std::count(rest.begin(), rest.end(), skipped), 0);
  EXPECT_EQ(rest_stats.crops_skipped, 1);
  EXPECT_EQ(rest_stats.crops_read + 1, all_stats.crops_read);
}

// Max-pooling keeps whatever was bright in any of the pooled frames: after a frame in which the sign was
// washed out (a flash, glare, a misplaced crop), the pool is white and reads nothing, so the newest crop is
// read on its own (without that retry 1 of these 12 frames gave the value, with it 7).
TEST(SpeedReader, AWashedOutFrameInThePoolDoesNotHideTheValue) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-digital", 7, "digital_sign", 40);
  ASSERT_FALSE(clip.sign.is_null());
  const int value = clip.sign["value_mph"].get<int>();
  const std::int64_t first = clip.sign["last_frame"].get<std::int64_t>() - 39;
  SpeedConfig config;
  config.sync_every = 1;
  config.full_frame_every = 0;
  ASSERT_EQ(config.led_frames, 2);
  int frames = 0, read = 0;
  for (std::size_t i = 1; i < clip.frames.size(); ++i) {
    const cv::Rect2f box = truth_box(clip.sign, first + static_cast<std::int64_t>(i));
    if (box.height < 50 || box.height > 90) continue;
    ++frames;
    cv::Mat washed = clip.frames[i - 1].clone();
    washed(cv::Rect(box) & cv::Rect(0, 0, washed.cols, washed.rows)).setTo(cv::Scalar(255, 255, 255));
    auto reader = make_reader(SpeedReaderMode::kSync, config);
    ASSERT_TRUE(reader);
    const std::vector<SpeedCandidate> candidates = {{box, SignKind::kDigitalSign}};
    reader->submit(0, 0.0, washed, candidates);
    for (const auto& r : reader->poll())
      EXPECT_FALSE(r.reading.parsed.value_mph) << "a white crop has no value";
    reader->submit(1, 1.0 / 30.0, clip.frames[i], candidates);
    for (const auto& r : reader->poll()) read += r.reading.parsed.value_mph == value;
  }
  ASSERT_GE(frames, 4);
  EXPECT_GE(read, frames / 2) << read << " of " << frames << " frames read after a washed-out one";
}

// The retry keeps a board's SPEED LIMIT legend too, which is what makes the board's value phase a limit:
// after a washed-out frame, every frame whose crop alone reads the legend still gives a reading of it.
TEST(SpeedReader, AWashedOutFrameInThePoolDoesNotHideABoardsLegend) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-board", 11, "message_board", 40);
  ASSERT_FALSE(clip.sign.is_null());
  const std::int64_t first = clip.sign["last_frame"].get<std::int64_t>() - 39;
  auto runtime = InferenceRuntime::create();
  ASSERT_TRUE(runtime) << runtime.error().message;
  auto ocr = Ocr::load(*runtime, OcrConfig{});
  ASSERT_TRUE(ocr) << ocr.error().message;
  SignReader alone(*ocr, OcrConfig{});
  SpeedConfig config;
  config.sync_every = 1;
  config.full_frame_every = 0;
  ASSERT_EQ(config.led_frames, 2);
  int legends = 0, kept = 0;
  for (std::size_t i = 1; i < clip.frames.size(); ++i) {
    const cv::Rect2f box = truth_box(clip.sign, first + static_cast<std::int64_t>(i));
    if (box.height < 50 || box.height > 100) continue;
    auto single = alone.read_led_board(clip.frames[i](crop_rect(box, clip.frames[i].size())).clone());
    ASSERT_TRUE(single) << single.error().message;
    if (!*single || !(*single)->parsed.limit_phrase || (*single)->parsed.value_mph) continue;
    ++legends;
    cv::Mat washed = clip.frames[i - 1].clone();
    washed(cv::Rect(box) & cv::Rect(0, 0, washed.cols, washed.rows)).setTo(cv::Scalar(255, 255, 255));
    auto reader = make_reader(SpeedReaderMode::kSync, config);
    ASSERT_TRUE(reader);
    const std::vector<SpeedCandidate> candidates = {{box, SignKind::kMessageBoard}};
    reader->submit(0, 0.0, washed, candidates);
    for (const auto& r : reader->poll())
      EXPECT_FALSE(r.reading.parsed.limit_phrase) << "a white crop has no text";
    reader->submit(1, 1.0 / 30.0, clip.frames[i], candidates);
    for (const auto& r : reader->poll()) kept += r.reading.parsed.limit_phrase ? 1 : 0;
  }
  ASSERT_GE(legends, 3);
  EXPECT_EQ(kept, legends);
}

// That retry is for a pool that read no value of a sign that shows one. A board whose pool read its SPEED
// LIMIT legend shows that phase, and its newest crop alone would read the same: it is one crop, not two.
TEST(SpeedReader, ABoardWhosePoolReadItsLegendIsNotReadAgain) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-board", 11, "message_board", 40);
  ASSERT_FALSE(clip.sign.is_null());
  const std::int64_t first = clip.sign["last_frame"].get<std::int64_t>() - 39;
  SpeedConfig config;
  config.sync_every = 1;
  config.full_frame_every = 0;
  ASSERT_EQ(config.led_frames, 2);
  auto reader = make_reader(SpeedReaderMode::kSync, config);
  ASSERT_TRUE(reader);
  int legends = 0;
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    const auto k = static_cast<std::int64_t>(i);
    const cv::Rect2f box = truth_box(clip.sign, first + k);
    if (box.height < 40 || box.height > 120) continue;
    const std::int64_t before = reader->stats().crops_read;
    reader->submit(k, static_cast<double>(k) / 30.0, clip.frames[i], {{box, SignKind::kMessageBoard}});
    const std::int64_t crops = reader->stats().crops_read - before;
    for (const auto& r : reader->poll()) {
      if (!r.reading.parsed.limit_phrase || r.reading.parsed.value_mph) continue;
      ++legends;
      EXPECT_EQ(crops, 1) << "frame " << k << " read '" << r.reading.text << "'";
    }
  }
  EXPECT_GE(legends, 5);
}

// In a low sun's glare a small sign's face joins the sky, nothing proposes it, and the whole frame's text
// pass first found unseen degraded 811's R2-1 at 83 px. The pass over the zoom window (upscaled 2x) reads
// dev R2-1s 25-45 px tall in 12 of 15 frames, the whole frame's pass in 4.
TEST(SpeedReader, ZoomWindowReadsASmallSignInGlare) {
  REQUIRE_MODELS();
  auto runtime = InferenceRuntime::create();
  ASSERT_TRUE(runtime) << runtime.error().message;
  auto ocr = Ocr::load(*runtime, OcrConfig{});
  ASSERT_TRUE(ocr) << ocr.error().message;
  SignReader reader(*ocr, OcrConfig{});
  int frames = 0, in_window = 0, in_frame = 0;
  for (const std::uint32_t seed : {11U, 12U, 13U}) {
    const Clip clip = render_clip("speed-static", seed, "r2_1", 40, 0,
                                  {.noise_std = 5.0, .jpeg_quality = 60, .glare = 0.7});
    ASSERT_FALSE(clip.sign.is_null());
    const int value = clip.sign["value_mph"].get<int>();
    const std::int64_t first =
        clip.sign["last_frame"].get<std::int64_t>() - static_cast<std::int64_t>(clip.frames.size()) + 1;
    for (std::size_t i = 0; i < clip.frames.size(); i += 4) {
      const cv::Rect2f truth = truth_box(clip.sign, first + static_cast<std::int64_t>(i));
      if (truth.height < 25.0F || truth.height > 45.0F) continue;
      ++frames;
      const auto reads_sign = [&](const Result<std::vector<SignReading>>& readings) {
        EXPECT_TRUE(readings) << readings.error().message;
        return readings && std::any_of(readings->begin(), readings->end(), [&](const SignReading& r) {
                 return r.parsed.value_mph == value && box_iou(r.box, truth) > 0.2;
               });
      };
      const cv::Mat& frame = clip.frames[i];
      in_window += reads_sign(reader.read_window(frame, zoom_window(SpeedConfig{}, frame.size()))) ? 1 : 0;
      in_frame += reads_sign(reader.read_frame(frame)) ? 1 : 0;
    }
  }
  std::cout << frames << " frames: window read " << in_window << ", whole frame " << in_frame << "\n";
  ASSERT_GE(frames, 6);
  EXPECT_GE(2 * in_window, frames);
  EXPECT_LE(2 * in_frame, in_window);
}

// At dusk in rain a digital sign's layout can be found while its panel line reads no value ("HEE E 观" on a
// 53 px sign of unseen degraded 797); that crop is then read as strokes too, as when no layout is found.
TEST(SpeedReader, DigitalSignWhoseLayoutReadsNoValueIsReadAsStrokes) {
  REQUIRE_MODELS();
  SpeedConfig config;
  config.sync_every = 1;
  config.full_frame_every = 0;
  config.led_frames = 1;
  int frames = 0, read = 0, wrong = 0, sure_wrong = 0;
  for (const std::uint32_t seed : {11U, 13U, 14U}) {
    const Clip clip = render_clip("speed-digital", seed, "digital_sign", 40, 1, kRainAtDusk);
    ASSERT_FALSE(clip.sign.is_null());
    const int value = clip.sign["value_mph"].get<int>();
    const std::int64_t first = clip.sign["last_frame"].get<std::int64_t>() - 39;
    auto reader = make_reader(SpeedReaderMode::kSync, config);
    ASSERT_TRUE(reader);
    for (std::size_t i = 0; i < clip.frames.size(); ++i) {
      const cv::Rect2f box = truth_box(clip.sign, first + static_cast<std::int64_t>(i));
      if (box.height < 40 || box.height > 80) continue;
      ++frames;
      reader->submit(static_cast<std::int64_t>(i), static_cast<double>(i) / 30.0, clip.frames[i],
                     {{box, SignKind::kDigitalSign}});
      for (const auto& r : reader->poll()) {
        const auto& v = r.reading.parsed.value_mph;
        read += v == value;
        if (v && *v != value && *v >= 10)
          ++wrong, sure_wrong += r.reading.parsed.value_confidence >= config.confirm.confident_reading;
      }
    }
  }
  std::cout << frames << " frames, " << read << " values read, " << wrong << " wrong (" << sure_wrong
            << " sure)\n";
  ASSERT_GE(frames, 12);
  // Measured: 27 of 48 read (22 without the strokes read); its 5 wrong values (1 without) were all unsure,
  // at value confidence 0.20-0.60, so none can confirm a limit with fewer than three agreeing readings.
  EXPECT_GE(read, frames / 2);
  EXPECT_EQ(sure_wrong, 0);
}

// A board candidate whose crop shows no LED panel with lit lines is not read as printed strokes: on the
// unseen degraded drives most LED candidates were on no sign (a board's trailer, night scenery), and those
// strokes reads were the costliest OCR of a pass. A printed sign's text is read through its own candidate:
// the crop a printed R2-1 candidate reads as SPEED LIMIT 45 reads as nothing when proposed as a board.
TEST(SpeedReader, ABoardCandidateShowingNoLedPanelReadsAsNothing) {
  REQUIRE_MODELS();
  cv::Mat frame(540, 960, CV_8UC3, cv::Scalar(90, 140, 110));
  const cv::Rect face(600, 150, 64, 80);
  frame(face).setTo(cv::Scalar(235, 235, 235));
  const cv::Scalar ink(20, 20, 20);
  cv::putText(frame, "SPEED", {606, 168}, cv::FONT_HERSHEY_SIMPLEX, 0.42, ink, 1, cv::LINE_AA);
  cv::putText(frame, "LIMIT", {610, 186}, cv::FONT_HERSHEY_SIMPLEX, 0.42, ink, 1, cv::LINE_AA);
  cv::putText(frame, "45", {610, 220}, cv::FONT_HERSHEY_SIMPLEX, 1.1, ink, 3, cv::LINE_AA);
  SpeedConfig config;
  config.sync_every = 1;
  config.full_frame_every = 0;
  config.led_frames = 1;
  const auto read_as = [&](SignKind kind) {
    auto reader = make_reader(SpeedReaderMode::kSync, config);
    EXPECT_TRUE(reader);
    if (!reader) return SignReading{};
    reader->submit(0, 0.0, frame, {{cv::Rect2f(face), kind}});
    const auto readings = reader->poll();
    EXPECT_EQ(readings.size(), 1U);
    return readings.empty() ? SignReading{} : readings.front().reading;
  };
  const SignReading printed = read_as(SignKind::kR2_1);
  ASSERT_TRUE(printed.parsed.value_mph) << printed.text;
  EXPECT_EQ(*printed.parsed.value_mph, 45);
  const SignReading board = read_as(SignKind::kMessageBoard);
  EXPECT_EQ(board.text, "");
  EXPECT_FALSE(board.parsed.value_mph);
}

// Every frame of a clip submitted to an async reader as fast as it takes them, then drained: all readings in
// poll order.
std::vector<SpeedReading> read_clip_async(SpeedReader& reader, const Clip& clip) {
  std::vector<SpeedReading> all;
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    const auto& p = clip.perception[i];
    reader.submit(p.frame, p.time_sec, clip.frames[i], speed_candidates(p.detections, clip.frames[i]));
    for (auto& r : reader.poll()) all.push_back(std::move(r));
  }
  reader.drain();
  for (auto& r : reader.poll()) all.push_back(std::move(r));
  return all;
}

TEST(SpeedReader, AsyncDeliversReadingsForSubmittedFrames) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-static", 3, "r2_1", 20);
  SpeedConfig config;
  config.ocr_hz = 20.0;
  config.full_frame_hz = 0.0;
  auto reader = make_reader(SpeedReaderMode::kAsync, config);
  ASSERT_TRUE(reader);
  const std::vector<SpeedReading> all = read_clip_async(*reader, clip);
  const auto s = reader->stats();
  EXPECT_EQ(s.submitted, 20);
  EXPECT_GE(s.passes, 1);
  // Every frame made a job (a candidate was always visible): each was either read or replaced.
  EXPECT_EQ(s.passes + s.jobs_replaced, 20);
  ASSERT_FALSE(all.empty());
  for (const auto& r : all) {
    EXPECT_GE(r.frame, clip.perception.front().frame);
    EXPECT_LE(r.frame, clip.perception.back().frame);
  }
  EXPECT_TRUE(std::is_sorted(all.begin(), all.end(),
                             [](const SpeedReading& a, const SpeedReading& b) { return a.frame < b.frame; }));
}

// Async with a full-frame rate: candidates and the whole frame are read by workers of their own, and one
// poll after drain() has both kinds, oldest first.
TEST(SpeedReader, AsyncReadsTheFullFrameBesideTheCandidates) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-static", 3, "r2_1", 20);
  SpeedConfig config;
  config.ocr_hz = 20.0;
  config.full_frame_hz = 10.0;
  auto reader = make_reader(SpeedReaderMode::kAsync, config);
  ASSERT_TRUE(reader);
  const std::vector<SpeedReading> all = read_clip_async(*reader, clip);
  const auto s = reader->stats();
  EXPECT_GE(s.passes, 1);
  EXPECT_GE(s.full_passes, 1);
  EXPECT_GT(s.full_frame_seconds, 0.0);
  EXPECT_LT(s.full_frame_seconds, s.ocr_seconds);
  const auto full = std::count_if(all.begin(), all.end(), [](const SpeedReading& r) { return r.full_frame; });
  EXPECT_GE(full, 1) << "the full-frame pass reads the sign's SPEED LIMIT";
  EXPECT_LT(full, static_cast<std::ptrdiff_t>(all.size())) << "and the candidate passes read it too";
  EXPECT_TRUE(std::is_sorted(all.begin(), all.end(),
                             [](const SpeedReading& a, const SpeedReading& b) { return a.frame < b.frame; }));
}

// Emulated live timing, in media time: a pass starts no sooner than a period (1/ocr_hz) after the last one
// and not before the last one is done, and its readings come back once it is done (emulated_crop_ms a crop),
// the same in every run. Readings still in flight after the last frame come with the final poll.
TEST(SpeedReader, EmulatedDeliversReadingsWhenTheLiveWorkerWouldHaveFinished) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-static", 3, "r2_1", 30);
  SpeedConfig config;
  config.ocr_hz = 10.0;
  config.full_frame_hz = 0.0;
  config.min_candidate_px = 16.0;
  config.emulated_crop_ms = 70.0;
  struct Delivery {
    std::int64_t frame, polled_at;
    std::optional<int> value;
    bool operator==(const Delivery&) const = default;
  };
  std::vector<std::vector<Delivery>> runs;
  for (int run = 0; run < 2; ++run) {
    auto reader = make_reader(SpeedReaderMode::kEmulated, config);
    ASSERT_TRUE(reader);
    std::vector<Delivery> got;
    for (std::size_t i = 0; i < clip.frames.size(); ++i) {
      const auto& p = clip.perception[i];
      for (const auto& r : reader->poll(p.time_sec))
        got.push_back({r.frame, p.frame, r.reading.parsed.value_mph});
      reader->submit(p.frame, p.time_sec, clip.frames[i], speed_candidates(p.detections, clip.frames[i]));
    }
    for (const auto& r : reader->poll()) got.push_back({r.frame, -1, r.reading.parsed.value_mph});
    EXPECT_EQ(reader->stats().crops_read, static_cast<std::int64_t>(got.size())) << "one reading per crop";
    runs.push_back(got);
  }
  EXPECT_EQ(runs[0], runs[1]) << "emulated timing is reproducible";
  const std::vector<Delivery>& got = runs[0];
  ASSERT_GE(got.size(), 4U);
  std::map<std::int64_t, int> crops_of_pass;
  for (const auto& d : got) ++crops_of_pass[d.frame];
  std::int64_t previous = -1;
  int previous_crops = 0;
  for (const auto& [frame, crops] : crops_of_pass) {
    if (previous >= 0) {
      // 30 fps: a 100 ms period is 3 frames, and a pass of n crops at 70 ms lasts 2.1 n frames.
      EXPECT_GE(frame - previous, std::max<std::int64_t>(3, static_cast<std::int64_t>(2.1 * previous_crops)))
          << "pass of frame " << frame << " after the pass of frame " << previous;
    }
    previous = frame;
    previous_crops = crops;
  }
  for (const auto& d : got) {
    if (d.polled_at < 0) continue;
    const int crops = crops_of_pass[d.frame];
    EXPECT_GE(d.polled_at - d.frame, static_cast<std::int64_t>(2.1 * crops))
        << "a reading of frame " << d.frame << " arrives once its pass of " << crops << " crops is done";
    // The pass starts when the worker is ready, up to a frame after the frame it reads.
    EXPECT_LE(d.polled_at - d.frame, static_cast<std::int64_t>(2.1 * crops) + 2) << "and no later";
  }
  EXPECT_LT(got.back().polled_at, 0) << "the pass of the last frames is delivered by the final poll";
}

TEST(SpeedStage, ThreeReadingsOrTwoWithAConfidentValueConfirm) {
  EXPECT_EQ(SpeedConfig{}.confirm.min_readings, 3);
  EXPECT_EQ(SpeedConfig{}.confirm.min_confident_readings, 2);
  EXPECT_DOUBLE_EQ(SpeedConfig{}.confirm.confident_reading, 0.75);
}

TEST(SpeedStage, AReadingWithAValueIsNotDisplacedByALegendAlone) {
  const TextContext digital{SignColour::kWhite, SignKind::kDigitalSign, false};
  const SpeedText limit_65 = parse_speed_text("SPEED LIMIT 65", digital);
  const SpeedText legend = parse_speed_text("SPEED LIMIT", digital);
  ASSERT_EQ(limit_65.value_mph, 65);
  ASSERT_FALSE(legend.value_mph);
  EXPECT_EQ(frame_vote(limit_65, 0.92F, legend, 0.99F).text.value_mph, 65);
  EXPECT_EQ(frame_vote(legend, 0.99F, limit_65, 0.5F).text.value_mph, 65);
  EXPECT_FLOAT_EQ(frame_vote(legend, 0.99F, limit_65, 0.5F).confidence, 0.5F);
  // Both without a value, or with the same value: the more confident one.
  const SpeedText limit = parse_speed_text("LIMIT", digital);
  EXPECT_EQ(frame_vote(legend, 0.5F, limit, 0.9F).text.normalized, limit.normalized);
  EXPECT_FLOAT_EQ(frame_vote(limit_65, 0.5F, parse_speed_text("SPEED LIMIT 65", digital), 0.9F).confidence,
                  0.9F);
}

TEST(SpeedStage, TheLegendOfTheReadingLeftOutStaysWithTheVote) {
  const TextContext digital{SignColour::kWhite, SignKind::kDigitalSign, false};
  const SpeedText value = parse_speed_text("50", digital);
  const SpeedText legend = parse_speed_text("SPEED LMIT 56", digital);  // 56 is no limit: no value
  ASSERT_EQ(value.value_mph, 50);
  ASSERT_FALSE(value.limit_phrase);
  ASSERT_FALSE(legend.value_mph);
  ASSERT_TRUE(legend.limit_phrase);
  for (const FrameVote& v : {frame_vote(value, 0.6F, legend, 0.9F), frame_vote(legend, 0.9F, value, 0.6F)}) {
    EXPECT_EQ(v.text.value_mph, 50);
    EXPECT_TRUE(v.text.limit_phrase);
  }
  // An advisory phrase is never lost either, whichever reading carries the value.
  const SpeedText slow = parse_speed_text("SLOW", digital);
  ASSERT_TRUE(slow.advisory_phrase);
  EXPECT_TRUE(frame_vote(value, 0.6F, slow, 0.9F).text.advisory_phrase);
  EXPECT_TRUE(frame_vote(slow, 0.9F, value, 0.6F).text.advisory_phrase);
}

TEST(SpeedStage, TwoValuesReadInOneFrameCancel) {
  const TextContext digital{SignColour::kWhite, SignKind::kDigitalSign, false};
  const SpeedText limit_65 = parse_speed_text("SPEED LIMIT 65", digital);
  const SpeedText misread =
      parse_speed_text("SPEED LIMIT Lo", {SignColour::kWhite, SignKind::kUnknown, false});
  ASSERT_EQ(misread.value_mph, 10);
  for (const FrameVote& v :
       {frame_vote(limit_65, 0.5F, misread, 0.9F), frame_vote(misread, 0.9F, limit_65, 0.5F)}) {
    EXPECT_FALSE(v.text.value_mph);
    EXPECT_EQ(v.text.cls, ReadingClass::kNone);
    EXPECT_TRUE(v.text.limit_phrase);  // the legend was still seen
  }
}

TEST(SpeedStage, AValueThatLostItsFirstDigitGivesWayToTheWholeValue) {
  const TextContext board{SignColour::kDark, SignKind::kMessageBoard, false};
  const SpeedText whole = parse_speed_text("25 MPH", board);
  const SpeedText partial = parse_speed_text("5 MPH", board);
  ASSERT_EQ(whole.value_mph, 25);
  ASSERT_EQ(partial.value_mph, 5);
  EXPECT_EQ(frame_vote(partial, 0.9F, whole, 0.5F).text.value_mph, 25);
  EXPECT_EQ(frame_vote(whole, 0.5F, partial, 0.9F).text.value_mph, 25);
  // 50 does not end 25: different values, no vote.
  EXPECT_FALSE(frame_vote(whole, 0.5F, parse_speed_text("50 MPH", board), 0.9F).text.value_mph);
}

TEST(SpeedStage, ConfirmsAStaticSignAndScoresIt) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-static", 5, "r2_1", 45);
  auto reader = make_reader(SpeedReaderMode::kSync);
  ASSERT_TRUE(reader);
  SpeedStage stage(std::move(reader), SpeedConfig{});
  std::vector<nlohmann::json> events;
  SpeedColumns last;
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    auto out = stage.step(clip.perception[i], clip.frames[i], ZoneState::kInside);
    for (auto& e : out.events) events.push_back(e);
    last = out.columns;
  }
  const int value = clip.sign["value_mph"].get<int>();
  ASSERT_TRUE(last.speed_limit_mph.has_value());
  EXPECT_EQ(*last.speed_limit_mph, value);
  EXPECT_EQ(last.speed_source, "static_sign");
  EXPECT_EQ(stage.limits_confirmed(), 1);
  const auto limit_event = std::find_if(events.begin(), events.end(), [](const nlohmann::json& e) {
    return e["type"] == "speed_limit" && e["field"] == "speed_limit_mph";
  });
  ASSERT_NE(limit_event, events.end());
  EXPECT_EQ((*limit_event)["to"], value);
  EXPECT_TRUE((*limit_event)["from"].is_null());
  EXPECT_FALSE((*limit_event)["reason"].get<std::string>().empty());

  // The same events scored against the drive's truth: this sign read, nothing wrong.
  nlohmann::json truth = {{"fps", 30.0}, {"signs", nlohmann::json::array({clip.sign})}};
  auto result = evaluate_speed(truth, events);
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_EQ((*result)["read"], 1);
  EXPECT_EQ((*result)["recall"], 1.0);
  EXPECT_EQ((*result)["wrong_value"], 0);
  EXPECT_EQ((*result)["confusion"][std::to_string(value)][std::to_string(value)], 1);
}

TEST(SpeedStage, ZoneEndClearsTheLimit) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-static", 5, "r2_1", 45);
  auto reader = make_reader(SpeedReaderMode::kSync);
  ASSERT_TRUE(reader);
  SpeedStage stage(std::move(reader), SpeedConfig{});
  for (std::size_t i = 0; i < clip.frames.size(); ++i)
    stage.step(clip.perception[i], clip.frames[i], ZoneState::kInside);
  FramePerception empty{
      clip.perception.back().frame + 1, clip.perception.back().time_sec + 0.033, {}, std::nullopt};
  auto out = stage.step(empty, clip.frames.back(), ZoneState::kOutside);
  EXPECT_FALSE(out.columns.speed_limit_mph.has_value());
  const bool cleared = std::any_of(out.events.begin(), out.events.end(), [](const nlohmann::json& e) {
    return e["field"] == "speed_limit_mph" && e["to"].is_null() &&
           e["reason"].get<std::string>().find("zone ended") != std::string::npos;
  });
  EXPECT_TRUE(cleared);
}

TEST(SpeedEval, CountsWrongValuesAdvisoryAndMisses) {
  const nlohmann::json truth = {{"fps", 30.0},
                                {"signs",
                                 {{{"id", 0},
                                   {"kind", "r2_1"},
                                   {"value_mph", 45},
                                   {"regulatory", true},
                                   {"first_legible_frame", 10},
                                   {"boxes", {{20, 100, 100, 20, 25}}}},
                                  {{"id", 1},
                                   {"kind", "r2_1"},
                                   {"value_mph", 55},
                                   {"regulatory", true},
                                   {"first_legible_frame", 40},
                                   {"boxes", {{50, 300, 100, 20, 25}}}},
                                  {{"id", 2},
                                   {"kind", "advisory_plaque"},
                                   {"value_mph", 35},
                                   {"regulatory", false},
                                   {"first_legible_frame", 70},
                                   {"boxes", {{80, 500, 100, 20, 20}}}},
                                  {{"id", 3},
                                   {"kind", "digital_sign"},
                                   {"value_mph", 60},
                                   {"regulatory", true},
                                   {"first_legible_frame", 90},
                                   {"boxes", {{95, 700, 100, 20, 30}}}}}}};
  const std::vector<nlohmann::json> events = {{{"type", "speed_sign"},
                                               {"frame", 20},
                                               {"class", "regulatory"},
                                               {"value_mph", 45},
                                               {"box", {101, 100, 20, 25}}},
                                              {{"type", "speed_sign"},
                                               {"frame", 50},
                                               {"class", "regulatory"},
                                               {"value_mph", 35},
                                               {"box", {300, 101, 20, 25}}},
                                              {{"type", "speed_sign"},
                                               {"frame", 80},
                                               {"class", "regulatory"},
                                               {"value_mph", 35},
                                               {"box", {500, 100, 20, 20}}},
                                              {{"type", "speed_sign"},
                                               {"frame", 81},
                                               {"class", "advisory"},
                                               {"value_mph", 35},
                                               {"box", {500, 100, 20, 20}}},
                                              {{"type", "state"}, {"frame", 85}}};
  auto r = evaluate_speed(truth, events);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ((*r)["signs"], 3);
  EXPECT_EQ((*r)["read"], 1);
  EXPECT_EQ((*r)["confirmations"], 3);
  EXPECT_EQ((*r)["correct_confirmations"], 1);
  EXPECT_EQ((*r)["wrong_value"], 1);
  EXPECT_EQ((*r)["advisory_as_limit"], 1);
  EXPECT_NEAR((*r)["precision"].get<double>(), 1.0 / 3.0, 1e-9);
  EXPECT_NEAR((*r)["recall"].get<double>(), 1.0 / 3.0, 1e-9);
  EXPECT_EQ((*r)["confusion"]["55"]["35"], 1);
  EXPECT_EQ((*r)["confusion"]["60"]["none"], 1);
  EXPECT_NEAR((*r)["seconds_to_confirm"]["median"].get<double>(), 10.0 / 30.0, 1e-9);
  EXPECT_NE(speed_eval_markdown(*r).find("| 55 | 35 | 1 |"), std::string::npos);
}

// A live source's confirmation can arrive after its sign has left the frame: it names the frame its box is
// from, and is scored against the sign there.
TEST(SpeedEval, ScoresALateConfirmationByTheFrameItsBoxIsFrom) {
  const nlohmann::json truth = {{"fps", 30.0},
                                {"signs",
                                 {{{"id", 0},
                                   {"kind", "r2_1"},
                                   {"value_mph", 45},
                                   {"regulatory", true},
                                   {"first_legible_frame", 10},
                                   {"boxes", {{20, 100, 100, 20, 25}, {21, 110, 100, 21, 26}}}}}}};
  nlohmann::json late = {{"type", "speed_sign"},      {"frame", 40},
                         {"class", "regulatory"},     {"value_mph", 45},
                         {"box", {110, 100, 21, 26}}, {"box_frame", 21}};
  auto r = evaluate_speed(truth, {late});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ((*r)["read"], 1);
  EXPECT_EQ((*r)["unmatched_limits"], 0);
  EXPECT_NEAR((*r)["seconds_to_confirm"]["median"].get<double>(), 30.0 / 30.0, 1e-9);
  late.erase("box_frame");
  r = evaluate_speed(truth, {late});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ((*r)["read"], 0);
  EXPECT_EQ((*r)["unmatched_limits"], 1);
}

// Three board passes: one read, one whose value phase is never legible (rightly unread), one showing both
// phases but missed. Of the passes showing both phases, one of two was read.
TEST(SpeedEval, CountsBoardPassesShowingBothPhasesApart) {
  const auto board = [](int id, int x, std::vector<int> phases) {
    return nlohmann::json{{"id", id},
                          {"kind", "message_board"},
                          {"value_mph", 45},
                          {"regulatory", true},
                          {"first_legible_frame", 10},
                          {"legible_phase_frames", phases},
                          {"boxes", {{20, x, 100, 60, 30}}}};
  };
  const nlohmann::json truth = {
      {"fps", 30.0}, {"signs", {board(0, 100, {12, 9}), board(1, 300, {39, 0}), board(2, 500, {3, 20})}}};
  const std::vector<nlohmann::json> events = {{{"type", "speed_sign"},
                                               {"frame", 20},
                                               {"class", "regulatory"},
                                               {"value_mph", 45},
                                               {"box", {101, 100, 60, 30}}}};
  auto r = evaluate_speed(truth, events);
  ASSERT_TRUE(r) << r.error().message;
  const auto& b = (*r)["board_passes"];
  EXPECT_EQ(b["passes"], 3);
  EXPECT_EQ(b["read"], 1);
  EXPECT_EQ(b["both_phases_legible"], 2);
  EXPECT_EQ(b["both_phases_legible_read"], 1);
  EXPECT_NE(
      speed_eval_markdown(*r).find("message-board passes read: 1/3 (of those showing both phases for >= 3 "
                                   "legible frames: 1/2)"),
      std::string::npos);
}

}  // namespace
}  // namespace workzone
