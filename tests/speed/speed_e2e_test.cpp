// End to end on short generated drives: rendered frames and their detections through SpeedStage, scored
// against the drive's speed_truth.json entry (the same JSON `workzone synth` writes) by evaluate_speed.
// One test per path of the law-aware output: a digital LED sign, a two-phase message board, text found
// only by the full-frame pass (tracked and read from then on), an advisory plaque, the async worker's drain
// at the end of input and the emulated live timing; plus one real advisory plaque from a shared dash-cam
// clip.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <optional>

#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include "speed/ocr_models.hpp"
#include "speed/render_clip.hpp"
#include "workzone/detect/cue_detector.hpp"
#include "workzone/speed/speed_eval.hpp"
#include "workzone/speed/speed_stage.hpp"

namespace workzone {
namespace {

struct StageRun {
  std::vector<nlohmann::json> events;
  std::vector<nlohmann::json> readings;
  SpeedColumns last;
  std::vector<SpeedColumns> columns;
};

StageRun run_stage(const Clip& clip, SpeedReaderMode mode, const SpeedConfig& config = {},
                   bool detections = true) {
  StageRun run;
  auto reader = make_reader(mode, config);
  if (!reader) return run;
  SpeedStage stage(std::move(reader), config);
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    FramePerception p = clip.perception[i];
    if (!detections) p.detections.clear();
    auto out = stage.step(p, clip.frames[i], ZoneState::kInside);
    for (auto& e : out.events) run.events.push_back(e);
    for (auto& r : out.readings) run.readings.push_back(r);
    run.columns.push_back(out.columns);
    run.last = out.columns;
  }
  auto tail = stage.finish(ZoneState::kInside);
  for (auto& e : tail.events) run.events.push_back(e);
  if (!tail.events.empty()) run.last = tail.columns;
  return run;
}

nlohmann::json score(const Clip& clip, const StageRun& run) {
  const nlohmann::json truth = {{"fps", 30.0}, {"signs", nlohmann::json::array({clip.sign})}};
  auto result = evaluate_speed(truth, run.events);
  EXPECT_TRUE(result) << result.error().message;
  return result ? *result : nlohmann::json{};
}

TEST(SpeedEndToEnd, DigitalSignConfirmsItsValue) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-digital", 4, "digital_sign", 60);
  ASSERT_FALSE(clip.frames.empty());
  const StageRun run = run_stage(clip, SpeedReaderMode::kSync);
  const int value = clip.sign["value_mph"].get<int>();
  ASSERT_TRUE(run.last.speed_limit_mph.has_value());
  EXPECT_EQ(*run.last.speed_limit_mph, value);
  EXPECT_EQ(run.last.speed_source, "digital_sign");
  const auto m = score(clip, run);
  EXPECT_EQ(m["read"], 1);
  EXPECT_EQ(m["wrong_value"], 0);
}

// Seed 7's signs are read late and often misread by text detection on the whole crop; the legend and the
// panel read as lines of their own confirm the first one (30) within its pass. Every reading names the track
// it went to.
TEST(SpeedEndToEnd, DigitalSignLegendAndPanelAreReadAsLines) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-digital", 7, "digital_sign", 60);
  ASSERT_FALSE(clip.frames.empty());
  const StageRun run = run_stage(clip, SpeedReaderMode::kSync);
  ASSERT_TRUE(run.last.speed_limit_mph.has_value());
  EXPECT_EQ(*run.last.speed_limit_mph, 30);
  EXPECT_EQ(run.last.speed_source, "digital_sign");
  int limit_lines = 0;
  for (const auto& r : run.readings) {
    ASSERT_TRUE(r.contains("track_id"));
    if (r["kind"] == "digital_sign" && r["class"] == "regulatory") {
      ++limit_lines;
      EXPECT_TRUE(r["track_id"].is_number());
      // Each line with one confidence per character, so the value's digits can be told from the rest.
      ASSERT_FALSE(r["lines"].empty()) << r["text"];
      for (const auto& line : r["lines"]) {
        const auto text = line["text"].get<std::string>();
        const auto code_points = std::count_if(text.begin(), text.end(), [](char c) {
          return (static_cast<unsigned char>(c) & 0xC0U) != 0x80U;
        });
        EXPECT_EQ(line["char_confidences"].size(), static_cast<std::size_t>(code_points)) << text;
        for (const auto& c : line["char_confidences"]) EXPECT_TRUE(c >= 0.0 && c <= 1.0) << c;
      }
      // The value's confidence is one of its characters', so no higher than the line's best character.
      double best_char = 0.0;
      for (const auto& line : r["lines"])
        for (const auto& c : line["char_confidences"]) best_char = std::max(best_char, c.get<double>());
      ASSERT_TRUE(r["value_confidence"].is_number()) << r["text"];
      EXPECT_GT(r["value_confidence"].get<double>(), 0.0) << r["text"];
      EXPECT_LE(r["value_confidence"].get<double>(), best_char + 0.005) << r["text"];
    }
  }
  EXPECT_GE(limit_lines, 3);
  EXPECT_EQ(score(clip, run)["wrong_value"], 0);
}

void expect_board_read(const Clip& clip, const StageRun& run) {
  const int value = clip.sign["value_mph"].get<int>();
  ASSERT_TRUE(run.last.speed_limit_mph.has_value())
      << "board " << clip.sign["text"] << " / " << clip.sign["text_b"];
  EXPECT_EQ(*run.last.speed_limit_mph, value);
  EXPECT_EQ(run.last.speed_source, "message_board");
  const auto m = score(clip, run);
  EXPECT_EQ(m["read"], 1);
  EXPECT_EQ(m["wrong_value"], 0);
}

TEST(SpeedEndToEnd, MessageBoardConfirmsFromItsTwoPhases) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-board", 4, "message_board", 100);
  ASSERT_FALSE(clip.frames.empty());
  expect_board_read(clip, run_stage(clip, SpeedReaderMode::kSync));
}

/// The frame the full-frame pass first read LIMIT on, and how many candidate readings of a board came after.
std::pair<std::int64_t, int> found_by_full_frame_pass(const StageRun& run) {
  std::int64_t found = -1;
  int region_reads = 0;
  for (const auto& r : run.readings) {
    if (r["full_frame"].get<bool>() && r["text"].get<std::string>().find("LIMIT") != std::string::npos &&
        found < 0)
      found = r["frame"].get<std::int64_t>();
    if (found >= 0 && !r["full_frame"].get<bool>() && r["kind"] == "message_board" &&
        r["frame"].get<std::int64_t>() > found)
      ++region_reads;
  }
  return {found, region_reads};
}

TEST(SpeedEndToEnd, TextOnlyTheFullFramePassFoundIsTrackedAndReadAtTheCandidateRate) {
  REQUIRE_MODELS();
  // No detections and no LED-panel proposals: the board is found by the full-frame pass alone. Once a
  // second, it finds it late in its pass, when it shows SPEED LIMIT. From then on its region is a candidate.
  const Clip clip = render_clip("speed-board", 4, "message_board", 100);
  ASSERT_FALSE(clip.frames.empty());
  SpeedConfig config;
  config.led_panels = false;
  config.full_frame_every = 30;
  config.window_every = 0;  // every pass of the whole frame
  const StageRun once = run_stage(clip, SpeedReaderMode::kSync, config, /*detections=*/false);
  const auto [found, region_reads] = found_by_full_frame_pass(once);
  ASSERT_GE(found, 0) << "the full-frame pass found the board";
  EXPECT_GE(region_reads, 2) << "its region is read on the following candidate passes";
  // Only the SPEED LIMIT phase was seen: no value, so no limit (a limit needs both on one board).
  EXPECT_FALSE(once.last.speed_limit_mph.has_value());
  // Three times a second (the default) a pass also finds it while it shows its value: read in both phases.
  config.full_frame_every = SpeedConfig{}.full_frame_every;
  config.window_every = SpeedConfig{}.window_every;
  expect_board_read(clip, run_stage(clip, SpeedReaderMode::kSync, config, /*detections=*/false));
}

TEST(SpeedEndToEnd, AdvisoryPlaqueIsAdvisoryNeverALimit) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-static", 4, "advisory_plaque", 60);
  ASSERT_FALSE(clip.frames.empty());
  const int value = clip.sign["value_mph"].get<int>();
  ASSERT_FALSE(clip.sign["regulatory"].get<bool>());
  const StageRun run = run_stage(clip, SpeedReaderMode::kSync);
  ASSERT_TRUE(run.last.advisory_mph.has_value());
  EXPECT_EQ(*run.last.advisory_mph, value);
  for (const auto& c : run.columns)
    if (c.speed_limit_mph) {
      EXPECT_NE(*c.speed_limit_mph, value) << "the plaque's value became a limit";
    }
  EXPECT_EQ(score(clip, run)["advisory_as_limit"], 0);
}

// Real footage (../shared/data/clips/phoenix.mp4, frames 240-340): a yellow SPEED HUMP warning sign with a
// "20 MPH" advisory plaque (W13-1P) below it, 11-29 px tall, passes on the right. With the cue detector's
// candidates and the full-frame pass, as `workzone run` has them, it is an advisory speed of 20 and never a
// limit.
TEST(SpeedEndToEnd, RealSpeedHumpPlaqueIsAdvisoryNeverALimit) {
  REQUIRE_MODELS();
  const std::filesystem::path video =
      std::filesystem::path(WORKZONE_SHARED_DIR) / "data" / "clips" / "phoenix.mp4";
  if (!std::filesystem::is_regular_file(video)) GTEST_SKIP() << "shared clip absent: " << video;
  cv::VideoCapture cap(video.string());
  ASSERT_TRUE(cap.isOpened()) << video;
  auto detector = CueDetector::create(CueDetectorConfig{});
  ASSERT_TRUE(detector) << detector.error().message;
  auto reader = make_reader(SpeedReaderMode::kSync);
  ASSERT_TRUE(reader);
  SpeedStage stage(std::move(reader), SpeedConfig{});
  std::optional<int> advisory;
  cv::Mat frame;
  for (std::int64_t k = 0; k <= 340 && cap.read(frame); ++k) {
    if (k < 240) continue;
    auto detections = (*detector)->detect(frame);
    ASSERT_TRUE(detections) << detections.error().message;
    const FramePerception p{k, static_cast<double>(k) / 30.0, *detections, std::nullopt};
    const SpeedStepOutput out = stage.step(p, frame, ZoneState::kInside);
    EXPECT_FALSE(out.columns.speed_limit_mph.has_value()) << "frame " << k;
    if (out.columns.advisory_mph) advisory = out.columns.advisory_mph;
  }
  EXPECT_EQ(advisory.value_or(0), 20);
}

// Once an R2-1 has been read (its "30" three times while small), the detector misses it, and the LEFT LANE
// CLOSED sign beside it, in exactly the frames a replay reads (every third): only the box predicted from the
// R2-1's track is read then, and it confirms the value. Without it the sign is not read again.
TEST(SpeedEndToEnd, ASignTheDetectorMissesIsReadWhereItsTrackPredictsIt) {
  REQUIRE_MODELS();
  Clip clip = render_clip("speed-static", 7, "r2_1", 60);
  ASSERT_FALSE(clip.frames.empty());
  const int value = clip.sign["value_mph"].get<int>();
  for (std::size_t i = 30; i < clip.perception.size(); i += 3)
    std::erase_if(clip.perception[i].detections,
                  [](const Detection& d) { return candidate_kind(d.class_name).has_value(); });
  SpeedConfig config;
  config.led_panels = false;
  config.white_signs = false;
  config.full_frame_every = 0;
  const auto count = [&](const StageRun& run, bool predicted) {
    return std::count_if(run.readings.begin(), run.readings.end(), [&](const nlohmann::json& r) {
      return r.contains("predicted") == predicted && r["value_mph"] == value;
    });
  };
  const StageRun with = run_stage(clip, SpeedReaderMode::kSync, config);
  config.predict_missed_frames = 0;
  const StageRun without = run_stage(clip, SpeedReaderMode::kSync, config);
  EXPECT_GE(count(with, true), 5) << "the predicted boxes read the value";
  EXPECT_EQ(count(without, true), 0);
  ASSERT_TRUE(with.last.speed_limit_mph.has_value());
  EXPECT_EQ(*with.last.speed_limit_mph, value);
  EXPECT_EQ(with.last.speed_source, "static_sign");
  EXPECT_EQ(score(clip, with)["wrong_value"], 0);
  EXPECT_FALSE(without.last.speed_limit_mph.has_value());
}

TEST(SpeedEndToEnd, AsyncReadingsStillInTheWorkerAreDrainedAtTheEnd) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-static", 5, "r2_1", 45);
  ASSERT_FALSE(clip.frames.empty());
  SpeedConfig config;
  config.ocr_hz = 60.0;
  auto reader = make_reader(SpeedReaderMode::kAsync, config);
  ASSERT_TRUE(reader);
  SpeedStage stage(std::move(reader), config);
  std::int64_t before = 0;
  for (std::size_t i = 0; i < clip.frames.size(); ++i)
    stage.step(clip.perception[i], clip.frames[i], ZoneState::kInside);
  before = stage.readings();
  // The last frame's job is still in the mailbox or being read when the input ends.
  const auto tail = stage.finish(ZoneState::kInside);
  EXPECT_GT(stage.readings(), before) << "finish() hands over what the worker still had";
  EXPECT_EQ(stage.reader().stats().passes > 0, true);
  (void)tail;
}

// The live timing emulated: readings come back as late as a live worker's, so the sign is confirmed no sooner
// than by a replay reading inline, and every run confirms it on the same frame.
TEST(SpeedEndToEnd, EmulatedLiveTimingConfirmsNoSoonerThanSyncAndTheSameEachRun) {
  REQUIRE_MODELS();
  const Clip clip = render_clip("speed-static", 5, "r2_1", 45);
  ASSERT_FALSE(clip.frames.empty());
  const int value = clip.sign["value_mph"].get<int>();
  const auto confirmed_at = [&](const StageRun& run) -> std::optional<std::int64_t> {
    for (const auto& e : run.events)
      if (e["type"] == "speed_limit" && e["field"] == "speed_limit_mph" && e["to"] == value)
        return e["frame"].get<std::int64_t>();
    return std::nullopt;
  };
  const StageRun sync = run_stage(clip, SpeedReaderMode::kSync);
  const StageRun first = run_stage(clip, SpeedReaderMode::kEmulated);
  const StageRun second = run_stage(clip, SpeedReaderMode::kEmulated);
  ASSERT_TRUE(confirmed_at(sync));
  ASSERT_TRUE(confirmed_at(first)) << "a clear sign is confirmed live too";
  EXPECT_GE(*confirmed_at(first), *confirmed_at(sync));
  EXPECT_EQ(first.events, second.events);
  EXPECT_EQ(first.readings, second.readings);
  for (const auto& r : first.readings) {
    if (r["full_frame"].get<bool>()) continue;
    EXPECT_GT(r["used_frame"].get<std::int64_t>(), r["frame"].get<std::int64_t>())
        << "a candidate's reading arrives after the frame it was taken from";
  }
  EXPECT_EQ(score(clip, first)["wrong_value"], 0);
}

// In a low sun's glare no detector proposes a small R2-1 (no detections here: its face joins the sky) and
// the whole frame's text pass finds it late in its 1-2 s of legibility (unseen degraded 811's at 83 px, too
// late for 15 frames of track). The zoom window's pass reads it from ~25 px, and its region covers the
// face whose legend its readings see: dev degraded seed 12's glared R2-1s are confirmed 14 and 5 frames
// sooner. Live, that text arrives a pass late, and its region starts in the frame it was read in.
TEST(SpeedEndToEnd, GlaredSignIsConfirmedSoonerFromTheZoomWindow) {
  REQUIRE_MODELS();
  const synth::RenderConfig glare = synth::speed_render_preset("speed-degraded", 12);
  ASSERT_GT(glare.glare, 0.0);
  int sooner = 0, live = 0;
  for (const int nth : {0, 1}) {
    const Clip clip = render_clip("speed-degraded", 12, "r2_1", 60, nth, glare);
    ASSERT_FALSE(clip.frames.empty());
    // The frame the sign's value was confirmed, or -1.
    const auto confirmed_at = [&](SpeedReaderMode mode, int window_every) -> std::int64_t {
      SpeedConfig config;
      config.window_every = window_every;
      const nlohmann::json s = score(clip, run_stage(clip, mode, config, /*detections=*/false));
      EXPECT_EQ(s["wrong_value"], 0);
      const auto& confirmations = s["signs_detail"][0]["confirmations"];
      return s["read"] == 1 ? confirmations[0]["frame"].get<std::int64_t>() : -1;
    };
    const std::int64_t windowed = confirmed_at(SpeedReaderMode::kSync, 1);
    const std::int64_t whole_frame = confirmed_at(SpeedReaderMode::kSync, 0);
    std::cout << "R2-1 " << nth << ": confirmed at frame " << windowed << " with the window, " << whole_frame
              << " without\n";
    ASSERT_GE(windowed, 0);
    EXPECT_TRUE(whole_frame < 0 || windowed <= whole_frame);
    if (whole_frame < 0 || windowed + 5 <= whole_frame) ++sooner;
    live += confirmed_at(SpeedReaderMode::kEmulated, 1) >= 0 ? 1 : 0;
  }
  EXPECT_EQ(sooner, 2);
  EXPECT_GE(live, 1);
}

}  // namespace
}  // namespace workzone
