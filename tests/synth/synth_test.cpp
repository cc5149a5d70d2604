#include "workzone/synth/synth.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include "workzone/detect/perception_io.hpp"

namespace workzone::synth {
namespace {

namespace fs = std::filesystem;

Scenario preset(const std::string& name, std::uint32_t seed) {
  auto config = scenario_preset(name, seed);
  EXPECT_TRUE(config.has_value());
  return build_scenario(*config);
}

std::string trace_text(const Scenario& s, const Camera& cam, const NoiseConfig& noise, double fps) {
  const TraceGenerator gen(s, cam, TraceConfig{}, noise);
  std::string out;
  for (std::int64_t k = 0; k < frame_count(s, fps); ++k)
    out += format_perception_line(gen.frame(k, fps)) + "\n";
  return out;
}

/// The GT's intervals sorted by start, as (state key, first, last).
std::vector<std::tuple<std::string, std::int64_t, std::int64_t>> intervals(const nlohmann::json& gt) {
  std::vector<std::tuple<std::string, std::int64_t, std::int64_t>> out;
  for (const auto& [key, list] : gt.begin().value().items()) {
    for (const auto& range : list)
      out.emplace_back(key, range[0].get<std::int64_t>(), range[1].get<std::int64_t>());
  }
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return std::get<1>(a) < std::get<1>(b); });
  return out;
}

std::vector<std::string> state_sequence_covering(const nlohmann::json& gt, std::int64_t frames) {
  std::vector<std::string> seq;
  std::int64_t next = 0;
  for (const auto& [key, first, last] : intervals(gt)) {
    EXPECT_EQ(first, next) << "gap or overlap before frame " << first;
    EXPECT_LE(first, last);
    next = last + 1;
    seq.push_back(key);
  }
  EXPECT_EQ(next, frames) << "intervals must end on the last frame";
  return seq;
}

TEST(SynthScenario, SameSeedSameTraceAndGroundTruthDifferentSeedDiffers) {
  const Camera cam = Camera::for_size(320, 180);
  const NoiseConfig noise;  // the mild defaults exercise every random draw
  const Scenario a = preset("short", 7), b = preset("short", 7), c = preset("short", 8);
  EXPECT_EQ(trace_text(a, cam, noise, 10.0), trace_text(b, cam, noise, 10.0));
  EXPECT_NE(trace_text(a, cam, noise, 10.0), trace_text(c, cam, noise, 10.0));
  EXPECT_EQ(scenario_to_json(a), scenario_to_json(b));
  EXPECT_NE(scenario_to_json(a), scenario_to_json(c));
  const auto gt_a = ground_truth_json(ground_truth_states(a, cam, 10.0, {}), "drive.mp4");
  const auto gt_b = ground_truth_json(ground_truth_states(b, cam, 10.0, {}), "drive.mp4");
  EXPECT_EQ(gt_a, gt_b);
}

TEST(SynthScenario, UnknownPresetIsAnError) {
  auto config = scenario_preset("motorway", 1);
  ASSERT_FALSE(config.has_value());
  EXPECT_NE(config.error().message.find("motorway"), std::string::npos);
}

TEST(SynthGroundTruth, DefaultCoversEveryFrameInStateOrder) {
  const Scenario s = preset("default", 3);
  const Camera cam = Camera::for_size(960, 540);
  const double fps = 30.0;
  const auto gt = ground_truth_json(ground_truth_states(s, cam, fps, {}), "drive.mp4");
  ASSERT_TRUE(gt.contains("drive.mp4"));
  for (const char* key : {"approaching", "inside", "exiting", "outside"})
    EXPECT_TRUE(gt["drive.mp4"].contains(key));
  const auto seq = state_sequence_covering(gt, frame_count(s, fps));
  EXPECT_EQ(seq, (std::vector<std::string>{"outside", "approaching", "inside", "exiting", "outside"}));
  // APPROACHING starts when the first sign is ~12 px tall: 1.72 m * 816 / 12 ~ 117 m before it.
  const auto [k, first, last] = intervals(gt)[1];
  const double z_at_onset = s.config.speed_mps * static_cast<double>(first) / fps;
  EXPECT_NEAR(220.0 - z_at_onset, 117.0, 3.0);
}

TEST(SynthGroundTruth, ResolutionDoesNotMoveTheStates) {
  const Scenario s = preset("default", 3);
  const auto big = ground_truth_states(s, Camera::for_size(960, 540), 10.0, {});
  const auto small = ground_truth_states(s, Camera::for_size(320, 180), 10.0, {});
  int differ = 0;
  for (std::size_t i = 0; i < big.size(); ++i) differ += big[i] != small[i];
  EXPECT_LE(differ, 1);
}

TEST(SynthGroundTruth, NoWorkzoneIsAllOutsideAndTwoZonesRepeat) {
  const Camera cam = Camera::for_size(320, 180);
  const Scenario none = preset("no-workzone", 1);
  const auto gt = ground_truth_json(ground_truth_states(none, cam, 10.0, {}), "drive.mp4");
  EXPECT_EQ(state_sequence_covering(gt, frame_count(none, 10.0)), std::vector<std::string>{"outside"});

  const Scenario two = preset("two-zones", 1);
  const auto gt2 = ground_truth_json(ground_truth_states(two, cam, 10.0, {}), "drive.mp4");
  EXPECT_EQ(state_sequence_covering(gt2, frame_count(two, 10.0)),
            (std::vector<std::string>{"outside", "approaching", "inside", "exiting", "outside", "approaching",
                                      "inside", "exiting", "outside"}));
}

TEST(SynthGeometry, BoxesGrowAndMoveOutwardAsTheCarApproaches) {
  const Scenario s = preset("default", 1);
  const Camera cam = Camera::for_size(960, 540);
  for (const SceneObject& o : s.objects) {
    if (o.class_name.empty()) continue;
    double last_h = 0.0, last_offset = 0.0;
    for (double t = 0.0; t < s.config.duration_s; t += 0.5) {
      const auto box = label_box(cam, o, s.config.speed_mps * t, t);
      if (!box) break;  // passed: never comes back
      const double offset = std::abs((box->x + box->width / 2) - cam.cx);
      EXPECT_GT(box->height, last_h) << kind_name(o.kind) << " at z=" << o.z;
      EXPECT_GE(offset, last_offset - 1e-9) << kind_name(o.kind) << " at z=" << o.z;
      last_h = box->height;
      last_offset = offset;
    }
    EXPECT_TRUE(!label_box(cam, o, s.route_length_m(), s.config.duration_s) || o.z > s.route_length_m())
        << "objects on the route are passed by the end";
  }
}

TEST(SynthTrace, CleanScoresGrowWithApparentSize) {
  const Scenario s = preset("default", 1);
  const Camera cam = Camera::for_size(960, 540);
  const TraceGenerator gen(s, cam, TraceConfig{}, NoiseConfig::none());
  std::size_t checked = 0;
  for (std::int64_t k = 0; k < frame_count(s, 10.0); ++k) {
    const auto p = gen.frame(k, 10.0);
    for (const auto& a : p.detections) {
      for (const auto& b : p.detections) {
        // Compare unclipped objects only (clipping shrinks the box, not the apparent size).
        if (a.box.x <= 0 || b.box.x <= 0 || a.box.br().x >= 960 || b.box.br().x >= 960) continue;
        if (a.box.height > b.box.height + 1.0) {
          EXPECT_GT(a.score, b.score);
          ++checked;
        }
      }
      EXPECT_GE(a.score, 0.0F);
      EXPECT_LE(a.score, 1.0F);
    }
  }
  EXPECT_GT(checked, 100U);
}

TEST(SynthTrace, NoiseParametersHaveTheirMeasuredEffect) {
  const Scenario s = preset("default", 5);
  const Camera cam = Camera::for_size(960, 540);
  const double fps = 30.0;
  const TraceGenerator clean(s, cam, TraceConfig{}, NoiseConfig::none());

  NoiseConfig miss_only = NoiseConfig::none();
  miss_only.miss = 0.3;
  const TraceGenerator missing(s, cam, TraceConfig{}, miss_only);
  NoiseConfig fp_only = NoiseConfig::none();
  fp_only.false_positives = 0.5;
  const TraceGenerator false_pos(s, cam, TraceConfig{}, fp_only);
  NoiseConfig jitter_only = NoiseConfig::none();
  jitter_only.jitter = 0.05;
  const TraceGenerator jittered(s, cam, TraceConfig{}, jitter_only);

  double n_clean = 0, n_missing = 0, n_fp = 0, sum_sq = 0, n_jitter = 0;
  const std::int64_t frames = frame_count(s, fps);
  for (std::int64_t k = 0; k < frames; ++k) {
    const auto c = clean.frame(k, fps);
    n_clean += static_cast<double>(c.detections.size());
    n_missing += static_cast<double>(missing.frame(k, fps).detections.size());
    n_fp += static_cast<double>(false_pos.frame(k, fps).detections.size() - c.detections.size());
    const auto j = jittered.frame(k, fps);
    ASSERT_EQ(j.detections.size(), c.detections.size());
    for (std::size_t i = 0; i < c.detections.size(); ++i) {
      if (c.detections[i].score < 0.2F) continue;  // away from the clamp at 0.01
      const double d = j.detections[i].score - c.detections[i].score;
      sum_sq += d * d;
      ++n_jitter;
      EXPECT_EQ(j.detections[i].box, c.detections[i].box);
    }
  }
  ASSERT_GT(n_clean, 3000.0);
  EXPECT_NEAR(1.0 - n_missing / n_clean, 0.3, 0.03);
  EXPECT_NEAR(n_fp / static_cast<double>(frames), 0.5, 0.06);
  EXPECT_NEAR(std::sqrt(sum_sq / n_jitter), 0.05, 0.005);
}

TEST(SynthRender, SameTimeSameFrameAndTheSceneMoves) {
  const Scenario s = preset("short", 2);
  const Camera cam = Camera::for_size(320, 180);
  Renderer r(s, cam, RenderConfig{});
  cv::Mat a, b, c;
  r.render(5.0, a);
  r.render(1.0, c);
  r.render(5.0, b);
  ASSERT_EQ(a.size(), cv::Size(320, 180));
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1) / static_cast<double>(a.total()), 2.0);
}

TEST(SynthRun, WritesAllFilesAndTheVideoDecodes) {
  const fs::path dir = fs::temp_directory_path() / "workzone_synth_test_run";
  fs::remove_all(dir);
  SynthConfig config;
  config.scenario = *scenario_preset("short", 4);
  config.scenario.duration_s = 2.0;
  config.width = 160;
  config.height = 96;
  config.fps = 10.0;
  auto summary = run_synth(config, dir.string());
  ASSERT_TRUE(summary.has_value()) << summary.error().message;
  EXPECT_EQ(summary->frames, 20);
  for (const char* f : {"drive.mp4", "ground_truth.json", "perception.jsonl", "scenario.json"})
    EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;

  cv::VideoCapture cap((dir / "drive.mp4").string());
  ASSERT_TRUE(cap.isOpened());
  int frames = 0;
  cv::Mat img;
  while (cap.read(img)) {
    EXPECT_EQ(img.size(), cv::Size(160, 96));
    ++frames;
  }
  EXPECT_EQ(frames, 20);

  auto trace = read_perception_file((dir / "perception.jsonl").string());
  ASSERT_TRUE(trace.has_value()) << trace.error().message;
  ASSERT_EQ(trace->size(), 20U);
  EXPECT_DOUBLE_EQ((*trace)[7].time_sec, 0.7);

  // The trace does not depend on whether video was rendered.
  std::stringstream with_video;
  with_video << std::ifstream(dir / "perception.jsonl").rdbuf();
  config.write_video = false;
  fs::remove(dir / "drive.mp4");
  ASSERT_TRUE(run_synth(config, dir.string()).has_value());
  std::stringstream without;
  without << std::ifstream(dir / "perception.jsonl").rdbuf();
  EXPECT_EQ(with_video.str(), without.str());
  EXPECT_FALSE(fs::exists(dir / "drive.mp4"));
  fs::remove_all(dir);
}

TEST(SynthRun, InvalidSettingsAreErrors) {
  SynthConfig config;
  config.width = 161;
  EXPECT_FALSE(validate(config).has_value());
  config = SynthConfig{};
  config.noise.miss = 1.5;
  EXPECT_FALSE(validate(config).has_value());
  config = SynthConfig{};
  config.fps = 0.0;
  EXPECT_FALSE(validate(config).has_value());
  EXPECT_TRUE(validate(SynthConfig{}).has_value());
}

TEST(SynthCli, BadScenarioExitsWithTwo) {
  const std::string cmd = std::string(WORKZONE_CLI_PATH) + " synth --scenario nope --no-video --out " +
                          (fs::temp_directory_path() / "workzone_synth_cli").string() + " 2>/dev/null";
  const int status = std::system(cmd.c_str());
  ASSERT_NE(status, -1);
  EXPECT_EQ(WEXITSTATUS(status), 2);
}

}  // namespace
}  // namespace workzone::synth
