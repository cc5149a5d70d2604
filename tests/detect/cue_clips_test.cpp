// Development harness on the shared real clips: the default pipeline (run_pipeline, speed reading off),
// scored against tests/data/labels/clips.json with the reference metric definitions. Prints one line per
// clip. Skips when ../shared is absent. Set WORKZONE_CUE_OUT=DIR to also write <clip>_timeline.csv files and
// WORKZONE_CUE_DEBUG=DIR to write every 15th frame with the detections drawn, WORKZONE_CUE_CONFIG=FILE.yaml
// to run another configuration, WORKZONE_CUE_DARKEN=F to scale every frame's brightness by F (plus sensor
// noise) to measure the low-light path.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "workzone/config/config.hpp"
#include "workzone/detect/cue_detector.hpp"
#include "workzone/eval/dataset.hpp"
#include "workzone/eval/metrics.hpp"
#include "workzone/pipeline/runner.hpp"
#include "workzone/temporal/temporal_core.hpp"

namespace fs = std::filesystem;
using namespace workzone;

namespace {

struct ClipRun {
  std::vector<std::int64_t> frames;
  std::vector<std::string> states;
  std::vector<double> c_yolo;
  double fps = 30;
  double night_frames = 0;
};

std::string env_or_empty(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

ClipRun run_clip(const fs::path& video, const Config& config, const std::string& debug_dir, double darken) {
  ClipRun run;
  if (darken != 1.0 || !debug_dir.empty()) {
    // Tuning aids on the detector alone: no verifier, the frames darkened or drawn.
    cv::VideoCapture cap(video.string());
    if (!cap.isOpened()) return run;
    run.fps = cap.get(cv::CAP_PROP_FPS) > 0 ? cap.get(cv::CAP_PROP_FPS) : 30.0;
    CueDetector detector(config.cue_detector);
    TemporalCore core(config.temporal);
    cv::Mat frame;
    cv::RNG rng(7);
    for (std::int64_t i = 0; cap.read(frame); ++i) {
      if (darken != 1.0) {
        cv::Mat noise(frame.size(), CV_16SC3);
        rng.fill(noise, cv::RNG::NORMAL, 0, 3);
        cv::Mat f16;
        frame.convertTo(f16, CV_16SC3, darken);
        cv::add(f16, noise, f16);
        f16.convertTo(frame, CV_8UC3);
      }
      auto dets = detector.detect(frame);
      EXPECT_TRUE(dets.has_value());
      if (!dets) break;
      if (detector.last_frame_night()) run.night_frames += 1;
      const TemporalOutput out =
          core.step(FramePerception{i, static_cast<double>(i) / run.fps, *dets, std::nullopt});
      run.frames.push_back(i);
      run.states.push_back(eval::normalise_state_label(to_string(out.state)));
      run.c_yolo.push_back(out.c_yolo);
      if (!debug_dir.empty() && i % 15 == 0) {
        cv::Mat vis = frame.clone();
        for (const Detection& d : *dets) cv::rectangle(vis, d.box, {0, 255, 0}, 1);
        cv::imwrite(debug_dir + "/" + video.stem().string() + "_" + std::to_string(i) + ".png", vis);
      }
    }
    return run;
  }
  // What `workzone run` does (crop verifier and scene verifier included), speed reading off.
  const fs::path out =
      fs::temp_directory_path() / ("wz_cueclips_" + std::to_string(::getpid()) + "_" + video.stem().string());
  RunOptions o;
  o.input = video.string();
  o.out_dir = out.string();
  o.speed_mode = "off";
  // A truncated video (negatives/test_small1.mp4 ends 3 frames early) is an error after its frames.
  auto summary = run_pipeline(config, o);
  if (!summary) std::printf("%s: %s\n", video.filename().c_str(), summary.error().message.c_str());
  std::ifstream csv(out / "timeline.csv");
  std::string line;
  std::getline(csv, line);  // header: frame,time_sec,state,c_yolo,...
  while (std::getline(csv, line)) {
    std::stringstream row(line);
    std::string frame, time, state, c_yolo;
    std::getline(row, frame, ',');
    std::getline(row, time, ',');
    std::getline(row, state, ',');
    std::getline(row, c_yolo, ',');
    run.frames.push_back(std::stoll(frame));
    run.states.push_back(eval::normalise_state_label(state));
    run.c_yolo.push_back(std::stod(c_yolo));
  }
  std::error_code ec;
  fs::remove_all(out, ec);
  return run;
}

}  // namespace

// WORKZONE_CUE_FRAME=clip.mp4:N runs frames N-4..N and prints the detections of frame N (tuning aid).
TEST(CueClips, TraceOneFrame) {
  const std::string spec = env_or_empty("WORKZONE_CUE_FRAME");
  if (spec.empty()) GTEST_SKIP() << "set WORKZONE_CUE_FRAME=clip.mp4:N to trace one frame";
  const auto colon = spec.find(':');
  const std::string clip = std::string(WORKZONE_SHARED_DIR) + "/data/clips/" + spec.substr(0, colon);
  const int target = std::stoi(spec.substr(colon + 1));
  cv::VideoCapture cap(clip);
  ASSERT_TRUE(cap.isOpened()) << clip;
  CueDetector detector;
  cv::Mat frame;
  for (int i = 0; i <= target && cap.read(frame); ++i) {
    if (i < target - 4) continue;
    auto dets = detector.detect(frame);
    ASSERT_TRUE(dets.has_value());
    if (i == target)
      for (const Detection& d : *dets)
        std::printf("%s %.2f [%.0f %.0f %.0f %.0f]\n", d.class_name.c_str(), d.score, d.box.x, d.box.y,
                    d.box.width, d.box.height);
  }
}

TEST(CueClips, RealClipsAgainstDevelopmentLabels) {
  if (!env_or_empty("WORKZONE_CUE_FRAME").empty()) GTEST_SKIP();
  const fs::path shared = WORKZONE_SHARED_DIR;
  if (!fs::exists(shared / "data/clips"))
    GTEST_SKIP() << "../shared/data/clips not found; skipping real-clip harness";
  auto gt = eval::read_ground_truth(std::string(WORKZONE_TEST_DATA_DIR) + "/labels/clips.json");
  ASSERT_TRUE(gt.has_value()) << gt.error().message;
  const std::string out_dir = env_or_empty("WORKZONE_CUE_OUT");
  const std::string debug_dir = env_or_empty("WORKZONE_CUE_DEBUG");
  const std::string only = env_or_empty("WORKZONE_CUE_ONLY");
  const double darken =
      env_or_empty("WORKZONE_CUE_DARKEN").empty() ? 1.0 : std::stod(env_or_empty("WORKZONE_CUE_DARKEN"));
  // Without WORKZONE_CUE_CONFIG: the default config (preset auto -> cue, since no model is set), so the
  // harness measures what `workzone run` does out of the box.
  Config config;
  if (const std::string path = env_or_empty("WORKZONE_CUE_CONFIG"); !path.empty()) {
    auto loaded = load_config(path);
    ASSERT_TRUE(loaded) << loaded.error().message;
    config = *loaded;
  }
  double acc_sum = 0;
  int n_clips = 0;
  int gt_events = 0, gt_hit = 0, pred_events = 0, pred_hit = 0, neg_inside = 0, neg_app = 0;
  for (const auto& [key, intervals] : *gt) {
    if (!only.empty() && key.find(only) == std::string::npos) continue;
    fs::path video = shared / "data/clips" / key;
    const bool negative = !fs::exists(video);
    if (negative) video = shared / "data/negatives" / key;
    if (!fs::exists(video)) continue;
    const ClipRun run = run_clip(video, config, debug_dir, darken);
    ASSERT_FALSE(run.frames.empty()) << video;
    if (!out_dir.empty()) {
      std::ofstream csv(out_dir + "/" + video.stem().string() + "_timeline.csv");
      csv << "frame,time_sec,state,c_yolo\n";
      for (std::size_t i = 0; i < run.frames.size(); ++i)
        csv << run.frames[i] << ',' << static_cast<double>(run.frames[i]) / run.fps << ',' << run.states[i]
            << ',' << run.c_yolo[i] << '\n';
    }
    const eval::VideoPrediction pred = eval::prediction_from_samples(run.frames, run.states, run.fps);
    const eval::MetricMap m = eval::evaluate_video(intervals, pred, eval::EvalOptions{});
    auto get = [&](const char* k) { return m.count(k) && m.at(k) ? *m.at(k) : -1.0; };
    int app = 0, ins = 0;
    for (std::size_t i = 0; i < run.states.size(); ++i) {
      if (run.states[i] == "approaching" && (i == 0 || run.states[i - 1] != "approaching")) ++app;
      if (run.states[i] == "inside" && (i == 0 || run.states[i - 1] != "inside")) ++ins;
    }
    std::printf(
        "%-22s acc %.3f  inside P %.2f R %.2f  pred_inside_events %d  approaching_activations %d  night "
        "%.0f\n",
        key.c_str(), get("frame_accuracy"), get("event_precision"), get("event_recall"), ins, app,
        run.night_frames);
    if (negative) {
      neg_inside += ins;
      neg_app += app;
      continue;
    }
    acc_sum += get("frame_accuracy");
    ++n_clips;
    gt_events += static_cast<int>(get("gt_event_count"));
    pred_events += static_cast<int>(get("pred_event_count"));
    if (get("event_recall") >= 0)
      gt_hit += static_cast<int>(get("event_recall") * get("gt_event_count") + 0.5);
    if (get("event_precision") >= 0)
      pred_hit += static_cast<int>(get("event_precision") * get("pred_event_count") + 0.5);
  }
  if (n_clips > 0)
    std::printf(
        "SUMMARY clips %d  mean frame acc %.3f  pooled inside recall %.3f (%d/%d) precision %.3f (%d/%d)  "
        "negatives: inside %d approaching %d\n",
        n_clips, acc_sum / n_clips, gt_events ? static_cast<double>(gt_hit) / gt_events : 0.0, gt_hit,
        gt_events, pred_events ? static_cast<double>(pred_hit) / pred_events : 0.0, pred_hit, pred_events,
        neg_inside, neg_app);
  EXPECT_EQ(neg_inside, 0);
  // The negatives are ~14 s in all, so one APPROACHING activation is already far above the 5/h budget.
  if (only.empty() && darken == 1.0 && env_or_empty("WORKZONE_CUE_CONFIG").empty()) {
    EXPECT_EQ(neg_app, 0);
    // Regression floors just under the default pipeline's result on the clips its model was trained on
    // (in-sample; the held-out figure is CropVerifier.CrossValidatedFrameAccuracy's).
    EXPECT_EQ(gt_hit, gt_events);
    EXPECT_GE(pred_hit, pred_events - 1);
    EXPECT_GE(acc_sum / n_clips, 0.78);
  }
}
