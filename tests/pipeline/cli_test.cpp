// End-to-end tests of `workzone run` through the CLI: replay against an independent implementation of the
// rules, outputs on a generated clip, and one clear error with a non-zero exit for each kind of bad input.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {
namespace fs = std::filesystem;

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

CommandResult run_command(const std::string& command) {
  CommandResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) r.output += buf.data();
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string cli() { return WORKZONE_CLI_PATH; }

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("workzone_cli_test_" + std::to_string(getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::pair<long, std::string>> timeline_states(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::pair<long, std::string>> out;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string frame, time, state;
    std::getline(row, frame, ',');
    std::getline(row, time, ',');
    std::getline(row, state, ',');
    out.emplace_back(std::stol(frame), state);
  }
  return out;
}

/// A random perception trace with correlated evidence: work-zone-like bursts of detections.
void write_random_trace(const fs::path& path, unsigned seed, int frames, double fps) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const char* classes[] = {"Cone",         "Drum",   "Arrow Board", "Temporary Traffic Control Sign: flagger",
                           "Work Vehicle", "Worker", "Bike Lane",   "Police Officer"};
  std::ofstream out(path);
  double level = 0;
  for (int f = 0; f < frames; ++f) {
    if (u(rng) < 0.01) level = u(rng);
    nlohmann::json dets = nlohmann::json::array();
    for (const char* c : classes) {
      if (u(rng) < level)
        dets.push_back({{"class", c},
                        {"score", std::min(1.0, level * (0.6 + 0.6 * u(rng)))},
                        {"box", {10, 10, 50, 80}}});
    }
    nlohmann::json rec = {{"frame", f}, {"time_sec", f / fps}, {"detections", dets}};
    if (u(rng) < 0.5) rec["clip"] = u(rng);
    out << rec.dump() << "\n";
  }
}

void expect_matches_reference(const fs::path& dir, const std::string& yaml,
                              const std::string& reference_json) {
  const fs::path trace = dir / "trace.jsonl";
  std::string config_arg;
  if (!yaml.empty()) {
    std::ofstream(dir / "config.yaml") << yaml;
    std::ofstream(dir / "reference.json") << reference_json;
    config_arg = " --config " + (dir / "config.yaml").string();
  }
  auto run = run_command(cli() + " run -q --replay-perception " + trace.string() + config_arg + " --out " +
                         (dir / "out").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  auto ref = run_command(std::string(WORKZONE_SOURCE_DIR) + "/tools/reference_temporal.py " + trace.string() +
                         (yaml.empty() ? "" : " " + (dir / "reference.json").string()) + " > " +
                         (dir / "reference.txt").string());
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  const auto ours = timeline_states(dir / "out" / "timeline.csv");
  std::ifstream in(dir / "reference.txt");
  long frame;
  std::string state;
  std::size_t i = 0, same = 0;
  std::set<std::string> seen;
  while (in >> frame >> state) {
    ASSERT_LT(i, ours.size());
    EXPECT_EQ(ours[i].first, frame);
    same += ours[i].second == state;
    seen.insert(state);
    ++i;
  }
  ASSERT_EQ(i, ours.size());
  EXPECT_EQ(same, ours.size()) << "frames differing from the reference implementation: "
                               << ours.size() - same;
  EXPECT_EQ(seen.size(), 4U) << "the trace should exercise all four states";
}

TEST(CliRun, ReplayMatchesIndependentImplementationWithDefaults) {
  const auto dir = scratch("replay_default");
  for (unsigned seed : {1U, 2U, 3U}) {
    write_random_trace(dir / "trace.jsonl", seed, 3000, 30.0);
    expect_matches_reference(dir, "", "");
  }
}

TEST(CliRun, ReplayMatchesIndependentImplementationWithCustomThresholds) {
  const auto dir = scratch("replay_custom");
  write_random_trace(dir / "trace.jsonl", 9, 3000, 15.0);
  expect_matches_reference(
      dir,
      "fusion:\n  clip_gate: 0.3\n  yolo_weight: 0.5\n  ema_beta: 0.2\nstate_machine:\n"
      "  approach_threshold: 0.25\n  entry_threshold: 0.55\n  exit_threshold: 0.4\n"
      "  outside_confirm_s: 1.0\n  approach_timeout_s: 4.0\n",
      R"({"clip_gate":0.3,"yolo_weight":0.5,"ema_beta":0.2,"approach":0.25,"entry":0.55,)"
      R"("exit":0.4,"confirm":1.0,"timeout":4.0})");
}

// The cue preset's scoring (unequal group weights, crowd gain) replayed with explicit keys: a replay keeps
// the paper preset under `auto`, so the weights must come from the YAML.
TEST(CliRun, ReplayMatchesIndependentImplementationWithWeightedCueScoring) {
  const auto dir = scratch("replay_weighted");
  write_random_trace(dir / "trace.jsonl", 4, 3000, 30.0);
  expect_matches_reference(
      dir,
      "fusion:\n  ema_beta: 0.05\nstate_machine:\n  approach_threshold: 0.15\n  entry_threshold: 0.5\n"
      "  exit_threshold: 0.25\n  outside_confirm_s: 2.0\ncue_scoring:\n  crowd_gain: 0.25\n"
      "  group_weights:\n    channelization: 4\n    signage: 1\n    equipment: 0.25\n    personnel: 0.5\n",
      R"({"ema_beta":0.05,"approach":0.15,"entry":0.5,"exit":0.25,"confirm":2.0,"crowd_gain":0.25,)"
      R"("weights":{"channelization":4,"signage":1,"equipment":0.25,"personnel":0.5}})");
}

TEST(CliRun, GeneratedClipEndToEndWithStrideAndOverlay) {
  const auto dir = scratch("synth");
  auto synth = run_command(cli() + " synth --scenario short --seed 5 --width 480 --height 270 --out " +
                           (dir / "drive").string());
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  auto run = run_command(cli() + " run -q --input " + (dir / "drive" / "drive.mp4").string() +
                         " --replay-perception " + (dir / "drive" / "perception.jsonl").string() +
                         " --stride 2 --overlay --out " + (dir / "run").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto rows = timeline_states(dir / "run" / "timeline.csv");
  ASSERT_GT(rows.size(), 10U);
  for (std::size_t i = 0; i < rows.size(); ++i)
    EXPECT_EQ(rows[i].first, static_cast<long>(2 * i));  // true indices
  std::set<std::string> states;
  for (const auto& r : rows) states.insert(r.second);
  EXPECT_TRUE(states.count("INSIDE")) << "the generated work zone should be entered";
  EXPECT_GT(fs::file_size(dir / "run" / "overlay.mp4"), 10000U);
  std::size_t thumbnails = 0;
  for (const auto& e : fs::directory_iterator(dir / "run" / "thumbnails"))
    thumbnails += e.path().extension() == ".jpg";
  const auto summary = nlohmann::json::parse(read_file(dir / "run" / "summary.json"));
  EXPECT_EQ(summary["frames"].get<std::size_t>(), rows.size());
  EXPECT_TRUE(summary["complete"].get<bool>());
  // Every transition in the timeline is an event, in order.
  std::ifstream events(dir / "run" / "events.jsonl");
  std::string line;
  std::size_t n_events = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) n_events += rows[i].second != rows[i - 1].second;
  std::size_t seen = 0;
  while (std::getline(events, line)) seen += nlohmann::json::parse(line)["type"] == "state";
  EXPECT_EQ(seen, n_events + (rows.front().second != "OUTSIDE"));
  EXPECT_EQ(thumbnails, seen) << "one thumbnail per transition";
}

TEST(CliRun, ImageFolderInputUsesGivenFps) {
  const auto dir = scratch("folder");
  auto synth =
      run_command(cli() + " synth --scenario short --seed 2 --width 320 --height 180 --duration 2 --out " +
                  (dir / "drive").string());
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  fs::create_directories(dir / "frames");
  auto extract = run_command("ffmpeg -loglevel error -i " + (dir / "drive" / "drive.mp4").string() +
                             " -frames:v 6 " + (dir / "frames").string() + "/f%03d.png");
  ASSERT_EQ(extract.exit_code, 0) << extract.output;
  // No detector model here: replaying the trace still needs the frames only for timing and overlay.
  auto run = run_command(cli() + " run -q --input " + (dir / "frames").string() +
                         " --fps 10 --replay-perception " + (dir / "drive" / "perception.jsonl").string() +
                         " --max-frames 6 --out " + (dir / "run").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(dir / "run" / "timeline.csv");
  std::string header, row;
  std::getline(in, header);
  for (int i = 0; i < 4; ++i) std::getline(in, row);
  EXPECT_EQ(row.substr(0, 11), "3,0.300000,") << row;  // frame 3 at 10 fps
}

// ---- bad input: one clear message naming the problem, a non-zero exit, no crash ----

void expect_clean_failure(const CommandResult& r, const std::string& needle) {
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_LT(r.exit_code, 128) << "crashed: " << r.output;
  EXPECT_NE(r.output.find("workzone: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
}

TEST(CliBadInput, MissingVideo) {
  const auto dir = scratch("bad_missing");
  expect_clean_failure(run_command(cli() + " run --input /nonexistent/clip.mp4 --out " + dir.string()),
                       "/nonexistent/clip.mp4: no such file");
}

TEST(CliBadInput, CorruptVideo) {
  const auto dir = scratch("bad_corrupt");
  std::ofstream(dir / "corrupt.mp4") << std::string(4096, 'x');
  expect_clean_failure(run_command(cli() + " run --input " + (dir / "corrupt.mp4").string() + " --out " +
                                   (dir / "out").string()),
                       "corrupt.mp4");
}

TEST(CliBadInput, TruncatedVideoKeepsFramesAlreadyWritten) {
  const auto dir = scratch("bad_truncated");
  auto synth = run_command(cli() + " synth --scenario short --seed 4 --width 320 --height 180 --out " +
                           (dir / "drive").string());
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  // Move the index to the front, then cut the file in half: the header promises frames the data lacks.
  const auto full = dir / "drive" / "drive.mp4";
  const auto ffmpeg = run_command("ffmpeg -loglevel error -y -i " + full.string() +
                                  " -c copy -movflags faststart " + (dir / "fast.mp4").string());
  ASSERT_EQ(ffmpeg.exit_code, 0) << ffmpeg.output;
  std::string fast = read_file(dir / "fast.mp4");
  std::ofstream(dir / "cut.mp4", std::ios::binary) << fast.substr(0, fast.size() / 2);
  auto r = run_command(cli() + " run --input " + (dir / "cut.mp4").string() + " --replay-perception " +
                       (dir / "drive" / "perception.jsonl").string() + " --out " + (dir / "out").string());
  expect_clean_failure(r, "cut.mp4");
  const auto rows = timeline_states(dir / "out" / "timeline.csv");
  EXPECT_GT(rows.size(), 5U) << "frames processed before the cut keep their outputs";
}

TEST(CliBadInput, MalformedYaml) {
  const auto dir = scratch("bad_yaml");
  std::ofstream(dir / "c.yaml") << "fusion: [1, 2\n";
  expect_clean_failure(run_command(cli() + " run --config " + (dir / "c.yaml").string() +
                                   " --replay-perception x.jsonl --out " + dir.string()),
                       "malformed YAML");
}

TEST(CliBadInput, UnknownConfigKey) {
  const auto dir = scratch("bad_key");
  std::ofstream(dir / "c.yaml") << "state_machine:\n  entry_treshold: 0.8\n";
  expect_clean_failure(run_command(cli() + " config " + (dir / "c.yaml").string()),
                       "state_machine.entry_treshold");
}

TEST(CliBadInput, WrongModelShape) {
  const auto dir = scratch("bad_model");
  std::ofstream(dir / "c.yaml") << "detector:\n  model: " << WORKZONE_FIXTURE_DIR
                                << "/detector_wrong_output.onnx\n";
  auto synth =
      run_command(cli() + " synth --scenario short --seed 1 --width 160 --height 90 --duration 1 --out " +
                  (dir / "drive").string());
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  expect_clean_failure(
      run_command(cli() + " run --config " + (dir / "c.yaml").string() + " --input " +
                  (dir / "drive" / "drive.mp4").string() + " --out " + (dir / "out").string()),
      "48 class names");
}

TEST(CliBadInput, MalformedJsonlLineNamesFileAndLine) {
  const auto dir = scratch("bad_jsonl");
  std::ofstream(dir / "t.jsonl") << R"({"frame": 0, "time_sec": 0.0, "detections": []})"
                                 << "\n"
                                 << R"({"frame": 1, "time_sec": 0.03, "detections": [{"class": "Cone"}]})"
                                 << "\n";
  auto r = run_command(cli() + " run --replay-perception " + (dir / "t.jsonl").string() + " --out " +
                       (dir / "out").string());
  expect_clean_failure(r, "t.jsonl:2");
  EXPECT_NE(r.output.find("score"), std::string::npos) << r.output;
  EXPECT_EQ(timeline_states(dir / "out" / "timeline.csv").size(), 1U);
}

TEST(CliBadInput, NoInputAtAll) {
  const auto dir = scratch("bad_none");
  expect_clean_failure(run_command(cli() + " run --out " + dir.string()), "nothing to run");
}

}  // namespace

namespace {
TEST(CliBatch, FolderOfVideosIsResumableAndSurvivesABrokenVideo) {
  const auto dir = scratch("batch");
  fs::create_directories(dir / "videos");
  auto synth =
      run_command(cli() + " synth --scenario short --seed 3 --width 160 --height 90 --duration 2 --out " +
                  (dir / "drive").string());
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  fs::copy_file(dir / "drive" / "drive.mp4", dir / "videos" / "a.mp4");
  fs::copy_file(dir / "drive" / "drive.mp4", dir / "videos" / "c.mp4");
  std::ofstream(dir / "videos" / "b.mp4") << "not a video";
  std::ofstream(dir / "c.yaml") << "detector:\n  model: " << WORKZONE_FIXTURE_DIR
                                << "/detector_v8.onnx\n  names: " << WORKZONE_FIXTURE_DIR
                                << "/detector_names.yaml\n";
  const std::string cmd = cli() + " run --config " + (dir / "c.yaml").string() + " --input " +
                          (dir / "videos").string() + " --out " + (dir / "out").string();
  auto first = run_command(cmd);
  EXPECT_EQ(first.exit_code, 1) << first.output;  // one video failed
  EXPECT_NE(first.output.find("b.mp4"), std::string::npos) << first.output;
  EXPECT_NE(first.output.find("2 processed, 0 already done, 1 failed"), std::string::npos) << first.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "a" / "timeline.csv"));
  EXPECT_TRUE(fs::exists(dir / "out" / "c" / "timeline.csv"));
  const auto summary = nlohmann::json::parse(read_file(dir / "out" / "batch_summary.json"));
  ASSERT_EQ(summary["failed"].size(), 1U);
  auto second = run_command(cmd);
  EXPECT_NE(second.output.find("0 processed, 2 already done, 1 failed"), std::string::npos) << second.output;
}
}  // namespace
