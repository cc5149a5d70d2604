// `run_pipeline` with the CLIP verifier and the scene classifier on the fixture models: solid-colour frames
// (an image folder) with replayed detections, so every c_clip and c_fused value is known in advance.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "workzone/pipeline/runner.hpp"

namespace workzone {
namespace {
namespace fs = std::filesystem;

const std::string kFixtures = WORKZONE_FIXTURE_DIR;

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("workzone_verify_run_" + std::to_string(getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// Nine 320x240 frames of BGR (180, 90, 150); detections Cone, Arrow Board, Worker at 0.9 on every frame
// except frames 4 and 5 (Cone only), so c_yolo = 0.675 above the gate and 0.225 below it.
fs::path make_inputs(const fs::path& dir) {
  fs::create_directories(dir / "frames");
  std::ofstream trace(dir / "perception.jsonl");
  for (int f = 0; f < 9; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "f%03d.png", f);
    cv::imwrite((dir / "frames" / name).string(), cv::Mat(240, 320, CV_8UC3, cv::Scalar(180, 90, 150)));
    nlohmann::json dets = nlohmann::json::array();
    dets.push_back({{"class", "Cone"}, {"score", 0.9}});
    if (f != 4 && f != 5) {
      dets.push_back({{"class", "Arrow Board"}, {"score", 0.9}});
      dets.push_back({{"class", "Worker"}, {"score", 0.9}});
    }
    trace << nlohmann::json{{"frame", f}, {"time_sec", f / 10.0}, {"detections", dets}}.dump() << "\n";
  }
  return dir;
}

struct Row {
  double c_yolo, c_fused;
  std::string c_clip;
};

std::vector<Row> read_timeline(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::vector<std::string> cells;
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    rows.push_back({std::stod(cells.at(3)), std::stod(cells.at(4)), cells.at(6)});
  }
  return rows;
}

TEST(VerifyRun, ClipScoresGatedFusedAndReported) {
#ifndef WORKZONE_HAVE_ORT
  GTEST_SKIP() << "no ONNX Runtime in this build";
#endif
  const fs::path dir = make_inputs(scratch("clip"));
  Config config;
  config.preset = kPresetPaper;
  apply_preset(config);  // paper: clip_gate 0.45, yolo_weight 0.6
  config.verifier.type = "clip";
  config.verifier.clip.image_encoder = kFixtures + "/clip_encoder.onnx";
  config.verifier.clip.text_embeddings = kFixtures + "/clip_text_embeddings.json";
  config.speed.enabled = false;
  RunOptions options;
  options.input = (dir / "frames").string();
  options.folder_fps = 10;
  options.replay_perception = (dir / "perception.jsonl").string();
  options.out_dir = (dir / "out").string();
  auto summary = run_pipeline(config, options);
  ASSERT_TRUE(summary) << summary.error().message;
  EXPECT_EQ(summary->verifier, "clip");
  // Above the gate on 0-3 and 6-8: called on 0 and 3 (every 3rd), then on 6 when the gate reopens.
  EXPECT_EQ(summary->verifier_calls, 3);

  const auto rows = read_timeline(dir / "out" / "timeline.csv");
  ASSERT_EQ(rows.size(), 9U);
  const double clip = 0.695243822;  // sigmoid(3 (0.457886 - 0.182969)), see clip_verifier_test
  for (int f = 0; f < 9; ++f) {
    if (f == 4 || f == 5) {
      EXPECT_EQ(rows[f].c_clip, "") << f;  // below the gate: not verified, not fused
      EXPECT_NEAR(rows[f].c_fused, rows[f].c_yolo, 1e-6) << f;
      continue;
    }
    EXPECT_NEAR(rows[f].c_yolo, 0.675, 1e-6) << f;
    EXPECT_NEAR(std::stod(rows[f].c_clip), clip, 1e-4) << f;
    EXPECT_NEAR(rows[f].c_fused, 0.6 * 0.675 + 0.4 * clip, 1e-5) << f;
  }
  std::ifstream in(dir / "out" / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["verifier"], "clip");
  EXPECT_EQ(j["verifier_calls"], 3);
  EXPECT_EQ(j["scene_context"], "none");
}

TEST(VerifyRun, SceneContextPresetChangesTheFusion) {
#ifndef WORKZONE_HAVE_ORT
  GTEST_SKIP() << "no ONNX Runtime in this build";
#endif
  const fs::path dir = make_inputs(scratch("context"));
  Config config;
  config.preset = kPresetPaper;
  apply_preset(config);
  config.verifier.type = "clip";
  config.verifier.every_n_frames = 1;
  config.verifier.clip.image_encoder = kFixtures + "/clip_encoder.onnx";
  config.verifier.clip.text_embeddings = kFixtures + "/clip_text_embeddings.json";
  config.speed.enabled = false;
  config.scene_context.enabled = true;
  config.scene_context.model = kFixtures + "/scene_classifier.onnx";
  config.scene_context.names = kFixtures + "/scene_names.txt";
  config.scene_context.every_n_frames = 3;
  // RGB (150, 90, 180) in ImageNet units is (0.451, -0.461, 1.332): "suburban" from the first frame on.
  config.scene_context.presets["suburban"].fusion = {{"yolo_weight", 0.5}, {"clip_gate", 0.2}};
  RunOptions options;
  options.input = (dir / "frames").string();
  options.folder_fps = 10;
  options.replay_perception = (dir / "perception.jsonl").string();
  options.out_dir = (dir / "out").string();
  auto summary = run_pipeline(config, options);
  ASSERT_TRUE(summary) << summary.error().message;
  EXPECT_EQ(summary->scene_context, "onnx:scene_classifier.onnx");
  EXPECT_EQ(summary->scene_context_changes, 1);
  // The suburban gate 0.2 lets frames 4-5 (c_yolo 0.225) be verified too: 9 calls with k = 1.
  EXPECT_EQ(summary->verifier_calls, 9);
  const auto rows = read_timeline(dir / "out" / "timeline.csv");
  ASSERT_EQ(rows.size(), 9U);
  const double clip = 0.695243822;
  for (int f = 0; f < 9; ++f) EXPECT_NEAR(rows[f].c_fused, 0.5 * rows[f].c_yolo + 0.5 * clip, 1e-5) << f;

  std::ifstream events(dir / "out" / "events.jsonl");
  std::string line;
  int context_events = 0;
  while (std::getline(events, line)) {
    const auto e = nlohmann::json::parse(line);
    if (e["type"] == "scene_context") {
      ++context_events;
      EXPECT_EQ(e["frame"], 0);
      EXPECT_EQ(e["context"], "suburban");
    }
  }
  EXPECT_EQ(context_events, 1);
  std::ifstream in(dir / "out" / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["scene_context"], "onnx:scene_classifier.onnx");
}

TEST(VerifyRun, ReplayWithoutVideoCannotVerify) {
  const fs::path dir = make_inputs(scratch("novideo"));
  Config config;
  config.verifier.type = "clip";
  config.verifier.clip.image_encoder = kFixtures + "/clip_encoder.onnx";
  config.verifier.clip.text_embeddings = kFixtures + "/clip_text_embeddings.json";
  RunOptions options;
  options.replay_perception = (dir / "perception.jsonl").string();
  options.out_dir = (dir / "out").string();
  auto summary = run_pipeline(config, options);
  ASSERT_FALSE(summary);
  EXPECT_NE(summary.error().message.find("verifier.type clip needs the video (--input)"), std::string::npos)
      << summary.error().message;
}

}  // namespace
}  // namespace workzone
