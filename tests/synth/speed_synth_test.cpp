// Speed-limit material of the synthetic drive: presets, ground truth, LED flicker and board phases, and
// that the older presets are untouched by it.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "workzone/speed/speed_text.hpp"
#include "workzone/synth/synth.hpp"

namespace workzone::synth {
namespace {

Scenario preset(const std::string& name, std::uint32_t seed) {
  auto config = scenario_preset(name, seed);
  EXPECT_TRUE(config.has_value()) << name;
  return build_scenario(*config);
}

TEST(SpeedSynth, OlderPresetsHaveNoSpeedSigns) {
  for (const char* name : {"default", "short", "no-workzone", "two-zones"})
    EXPECT_FALSE(has_speed_signs(preset(name, 1))) << name;
}

TEST(SpeedSynth, PresetsPlaceTheirKindsWithPlausibleDistinctValues) {
  const std::map<std::string, std::map<std::string, int>> expected = {
      {"speed-static", {{"r2_1", 4}, {"advisory_plaque", 1}}},
      {"speed-digital", {{"digital_sign", 4}, {"advisory_plaque", 1}}},
      {"speed-board", {{"message_board", 4}}},
      {"speed-mixed", {{"r2_1", 2}, {"digital_sign", 1}, {"message_board", 1}, {"advisory_plaque", 1}}},
      {"speed-degraded", {{"r2_1", 2}, {"digital_sign", 2}, {"message_board", 1}, {"advisory_plaque", 1}}},
      {"demo", {{"r2_1", 2}, {"digital_sign", 1}, {"message_board", 1}, {"advisory_plaque", 1}}}};
  const Camera cam = Camera::for_size(960, 540);
  for (const auto& [name, kinds] : expected) {
    const Scenario s = preset(name, 11);
    EXPECT_NEAR(s.config.speed_mps, 29.0, 1e-9) << "65 mph";
    const auto truth = speed_truth_json(s, cam, 30.0);
    std::map<std::string, int> got;
    int previous = 0;
    for (const auto& sign : truth["signs"]) {
      ++got[sign["kind"].get<std::string>()];
      const int v = sign["value_mph"].get<int>();
      EXPECT_TRUE(plausible_limit(v)) << v;
      EXPECT_NE(v, previous) << "neighbouring signs differ, so each reading is attributable";
      previous = v;
      EXPECT_EQ(sign["regulatory"].get<bool>(), sign["kind"] != "advisory_plaque");
      // Legible for roughly 1-2 s at 65 mph: the window between first legible and last visible frame.
      const double legible_s =
          static_cast<double>(sign["last_frame"].get<int>() - sign["first_legible_frame"].get<int>()) / 30.0;
      EXPECT_GT(legible_s, 0.6) << name << " " << sign["kind"];
      EXPECT_LT(legible_s, 2.5) << name << " " << sign["kind"];
      EXPECT_EQ(sign["boxes"].size(),
                static_cast<std::size_t>(sign["last_frame"].get<int>() - sign["first_frame"].get<int>() + 1));
    }
    EXPECT_EQ(got, kinds) << name;
  }
}

TEST(SpeedSynth, DemoDriveShowsPlainRoadFirstThenOneZone) {
  // scripts/demo.sh's drive: some seconds of OUTSIDE before the first warning sign is in view, then
  // APPROACHING, one INSIDE stretch with every speed sign, EXITING and OUTSIDE again.
  const Scenario s = preset("demo", 7);
  const auto states = ground_truth_states(s, Camera::for_size(960, 540), 30.0, GroundTruthConfig{});
  std::vector<std::pair<ZoneState, std::size_t>> runs;
  for (std::size_t i = 0; i < states.size(); ++i)
    if (runs.empty() || runs.back().first != states[i]) runs.emplace_back(states[i], i);
  ASSERT_EQ(runs.size(), 5U);
  EXPECT_EQ(runs[0].first, ZoneState::kOutside);
  EXPECT_EQ(runs[1].first, ZoneState::kApproaching);
  EXPECT_EQ(runs[2].first, ZoneState::kInside);
  EXPECT_EQ(runs[3].first, ZoneState::kExiting);
  EXPECT_EQ(runs[4].first, ZoneState::kOutside);
  EXPECT_GE(runs[1].second, 5U * 30U) << "at least 5 s of plain road first";
  EXPECT_LE(states.size(), 45U * 30U) << "short enough for a quick demo";
}

TEST(SpeedSynth, PostedLimitFollowsRegulatorySignsInOrder) {
  const Scenario s = preset("speed-static", 4);
  const auto truth = speed_truth_json(s, Camera::for_size(960, 540), 30.0);
  std::vector<std::pair<double, int>> regulatory;
  for (const auto& sign : truth["signs"])
    if (sign["regulatory"].get<bool>())
      regulatory.emplace_back(sign["z"].get<double>(), sign["value_mph"].get<int>());
  std::sort(regulatory.begin(), regulatory.end());
  const auto& posted = truth["posted_limit"];
  ASSERT_EQ(posted.size(), regulatory.size());
  for (std::size_t i = 0; i < posted.size(); ++i) {
    EXPECT_EQ(posted[i]["mph"].get<int>(), regulatory[i].second);
    // In force from the frame the car passes the sign.
    EXPECT_EQ(posted[i]["from_frame"].get<std::int64_t>(),
              static_cast<std::int64_t>(std::ceil(regulatory[i].first / 29.0 * 30.0)));
    if (i > 0) {
      EXPECT_EQ(posted[i]["from_frame"].get<std::int64_t>(),
                posted[i - 1]["to_frame"].get<std::int64_t>() + 1);
    }
  }
}

/// Lit LED pixels (bright, saturated amber) inside a box.
int lit_pixels(const cv::Mat& img, const cv::Rect& box) {
  cv::Mat hsv;
  cv::cvtColor(img(box & cv::Rect(0, 0, img.cols, img.rows)), hsv, cv::COLOR_BGR2HSV);
  cv::Mat mask;
  cv::inRange(hsv, cv::Scalar(10, 120, 150), cv::Scalar(30, 255, 255), mask);
  return cv::countNonZero(mask);
}

TEST(SpeedSynth, DigitalSignFlickersInSomeFramesOnly) {
  const Scenario s = preset("speed-digital", 2);
  const Camera cam = Camera::for_size(960, 540);
  const auto truth = speed_truth_json(s, cam, 30.0);
  const auto& sign = truth["signs"][0]["kind"] == "digital_sign" ? truth["signs"][0] : truth["signs"][1];
  ASSERT_EQ(sign["kind"], "digital_sign");
  RenderConfig rc;
  rc.noise_std = 0.0;
  Renderer renderer(s, cam, rc);
  // Render the sign at a fixed position but at successive times: only the flicker changes.
  std::vector<int> lit;
  const std::int64_t k = sign["last_frame"].get<std::int64_t>() - 10;
  cv::Rect box;
  for (const auto& b : sign["boxes"])
    if (b[0].get<std::int64_t>() == k)
      box = cv::Rect(
          cv::Rect2d(b[1].get<double>(), b[2].get<double>(), b[3].get<double>(), b[4].get<double>()));
  ASSERT_GT(box.area(), 0);
  for (int i = 0; i < 30; ++i) {
    const double t = static_cast<double>(k) / 30.0 + i * 1e-3;  // 1 ms apart: motion < 0.1 px
    cv::Mat img;
    renderer.render(t, img);
    lit.push_back(lit_pixels(img, box));
  }
  const int max = *std::max_element(lit.begin(), lit.end());
  ASSERT_GT(max, 20) << "the digits are lit amber";
  const auto dark = std::count_if(lit.begin(), lit.end(), [&](int v) { return v < max * 0.9; });
  EXPECT_GT(dark, 3) << "PWM leaves rows dark in some frames";
  EXPECT_LT(dark, 27) << "but not in most";
}

TEST(SpeedSynth, MessageBoardAlternatesPhases) {
  Scenario s = preset("speed-board", 2);
  const SceneObject* board = nullptr;
  for (const auto& o : s.objects)
    if (o.kind == ObjectKind::kMessageBoard) board = &o;
  ASSERT_NE(board, nullptr);
  EXPECT_EQ(board->text, "SPEED\nLIMIT");
  EXPECT_EQ(board->text_b, std::to_string(board->speed_mph) + "\nMPH");
  EXPECT_DOUBLE_EQ(board->phase_s, 1.5);
}

// The truth counts each board's legible frames per phase, as rendered: every legible frame in one of them.
TEST(SpeedSynth, BoardTruthCountsLegibleFramesPerPhase) {
  const Scenario s = preset("speed-board", 11);
  const auto truth = speed_truth_json(s, Camera::for_size(960, 540), 30.0);
  int boards = 0, one_phase_only = 0;
  for (const auto& sign : truth["signs"]) {
    if (sign["kind"] != "message_board") continue;
    ++boards;
    const auto& phases = sign["legible_phase_frames"];
    ASSERT_EQ(phases.size(), 2U);
    const auto a = phases[0].get<std::int64_t>(), b = phases[1].get<std::int64_t>();
    EXPECT_EQ(a + b,
              sign["last_frame"].get<std::int64_t>() - sign["first_legible_frame"].get<std::int64_t>() + 1);
    one_phase_only += a == 0 || b == 0;
  }
  EXPECT_EQ(boards, 4);
  // The third board of this drive shows only SPEED LIMIT while it is legible (1.3 s of a 3 s cycle).
  EXPECT_EQ(one_phase_only, 1);
}

TEST(SpeedSynth, DegradedPresetRendersDegradationAndValidatesRanges) {
  bool any = false;
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    const RenderConfig r = speed_render_preset("speed-degraded", seed);
    any |= r.blur_sigma > 0 || r.rain > 0 || r.night > 0 || r.glare > 0;
    EXPECT_TRUE(r.blur_sigma > 0 || r.rain > 0 || r.night > 0 || r.glare > 0) << seed;
  }
  EXPECT_TRUE(any);
  const RenderConfig clean = speed_render_preset("speed-static", 1);
  EXPECT_EQ(clean.blur_sigma, 0.0);
  EXPECT_EQ(clean.night, 0.0);
  SynthConfig c;
  c.render.night = 1.5;
  EXPECT_FALSE(validate(c));
  c.render.night = 0.5;
  c.render.blur_sigma = -1.0;
  EXPECT_FALSE(validate(c));
  c.render.blur_sigma = 1.0;
  EXPECT_TRUE(validate(c));
}

TEST(SpeedSynth, RenderConditionNamesEachDegradationOnce) {
  RenderConfig r;
  EXPECT_EQ(render_condition(r), "clear");
  r.blur_sigma = 0.7;  // rain's own softening is not a blur condition
  r.rain = 0.6;
  EXPECT_EQ(render_condition(r), "rain");
  r.blur_sigma = 1.0;
  r.night = 0.4;
  EXPECT_EQ(render_condition(r), "rain+night+blur");
  EXPECT_EQ(render_json(r)["night"], 0.4);
  // Every degraded seed is some condition other than clear.
  for (std::uint32_t seed = 1; seed <= 20; ++seed)
    EXPECT_NE(render_condition(speed_render_preset("speed-degraded", seed)), "clear") << seed;
}

TEST(SpeedSynth, NightDarkensTheRoadMoreThanTheSigns) {
  const Scenario s = preset("speed-static", 3);
  const Camera cam = Camera::for_size(480, 270);
  RenderConfig day, night;
  day.noise_std = night.noise_std = 0.0;
  night.night = 1.0;
  cv::Mat a, b;
  Renderer(s, cam, day).render(5.0, a);
  Renderer(s, cam, night).render(5.0, b);
  cv::Mat ga, gb;
  cv::cvtColor(a, ga, cv::COLOR_BGR2GRAY);
  cv::cvtColor(b, gb, cv::COLOR_BGR2GRAY);
  const cv::Rect road(200, 220, 80, 40);  // asphalt in front of the car
  EXPECT_LT(cv::mean(gb(road))[0], 0.25 * cv::mean(ga(road))[0]);
  // A white pixel keeps over half its level.
  double lo, hi;
  cv::minMaxLoc(gb, &lo, &hi);
  EXPECT_GT(hi, 120.0);
}

TEST(SpeedSynth, RunWritesSpeedTruthOnlyForSpeedPresets) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("workzone_speed_synth_" + std::to_string(getpid()));
  fs::remove_all(dir);
  for (const char* name : {"short", "speed-mixed"}) {
    SynthConfig c;
    auto sc = scenario_preset(name, 1);
    ASSERT_TRUE(sc);
    c.scenario = *sc;
    c.write_video = false;
    ASSERT_TRUE(run_synth(c, (dir / name).string()));
  }
  EXPECT_FALSE(fs::exists(dir / "short" / "speed_truth.json"));
  ASSERT_TRUE(fs::exists(dir / "speed-mixed" / "speed_truth.json"));
  std::ifstream in(dir / "speed-mixed" / "speed_truth.json");
  const auto truth = nlohmann::json::parse(in);
  EXPECT_EQ(truth["signs"].size(), 5U);
  EXPECT_EQ(truth["fps"], 30.0);
  EXPECT_EQ(truth["render"]["condition"], "clear");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace workzone::synth
