// The runner's sink contract: write() once per processed frame in order, finish() once, complete or not.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "workzone/pipeline/runner.hpp"

namespace workzone {
namespace {
namespace fs = std::filesystem;

struct Record {
  std::vector<std::int64_t> frames;
  std::vector<std::string> states;
  int finished = 0;
  bool complete = false;
  std::string error;
  std::int64_t summary_frames = -1;
};

class RecordingSink : public FrameSink {
 public:
  RecordingSink(Record* record, std::int64_t fail_at) : record_(record), fail_at_(fail_at) {}
  Status write(const FrameResult& f) override {
    if (f.perception.frame == fail_at_)
      return fail("recording sink: refused frame " + std::to_string(fail_at_));
    record_->frames.push_back(f.perception.frame);
    record_->states.push_back(to_string(f.temporal.state));
    return {};
  }
  Status finish(const RunSummary& s) override {
    ++record_->finished;
    record_->complete = s.complete();
    record_->error = s.error.value_or("");
    record_->summary_frames = s.frames;
    return {};
  }

 private:
  Record* record_;
  std::int64_t fail_at_;
};

fs::path write_trace(const std::string& name, int frames) {
  const fs::path dir = fs::temp_directory_path() / ("workzone_sinks_test_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream out(dir / "trace.jsonl");
  for (int f = 0; f < frames; ++f) {
    nlohmann::json dets = nlohmann::json::array();
    if (f >= 5)
      for (const char* c : {"Cone", "Arrow Board", "Worker"})
        dets.push_back({{"class", c}, {"score", 0.9}, {"box", {1, 1, 5, 5}}});
    out << nlohmann::json{{"frame", f}, {"time_sec", f / 10.0}, {"detections", dets}}.dump() << "\n";
  }
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(FrameSinks, EveryFrameOnceInOrderThenOneFinish) {
  const fs::path dir = write_trace("complete", 40);
  Record record;
  RunOptions options;
  options.replay_perception = (dir / "trace.jsonl").string();
  options.out_dir = (dir / "out").string();
  options.stride = 2;
  options.extra_sinks.push_back(
      [&]() -> Result<std::unique_ptr<FrameSink>> { return std::make_unique<RecordingSink>(&record, -1); });
  auto summary = run_pipeline(Config{}, options);
  ASSERT_TRUE(summary) << summary.error().message;
  std::vector<std::int64_t> want;
  for (int f = 0; f < 40; f += 2) want.push_back(f);
  EXPECT_EQ(record.frames, want);
  EXPECT_EQ(record.finished, 1);
  EXPECT_TRUE(record.complete);
  EXPECT_EQ(record.summary_frames, 20);
  // The sink saw the states timeline.csv has.
  std::istringstream csv(slurp(dir / "out" / "timeline.csv"));
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> states;
  while (std::getline(csv, line)) {
    const auto a = line.find(',');
    const auto b = line.find(',', a + 1);
    states.push_back(line.substr(b + 1, line.find(',', b + 1) - b - 1));
  }
  EXPECT_EQ(states, record.states);
  EXPECT_NE(std::find(states.begin(), states.end(), "APPROACHING"), states.end());
}

TEST(FrameSinks, ASinkErrorStopsTheRunAndEverySinkIsFinished) {
  const fs::path dir = write_trace("failing", 40);
  Record record;
  RunOptions options;
  options.replay_perception = (dir / "trace.jsonl").string();
  options.out_dir = (dir / "out").string();
  options.extra_sinks.push_back(
      [&]() -> Result<std::unique_ptr<FrameSink>> { return std::make_unique<RecordingSink>(&record, 7); });
  auto summary = run_pipeline(Config{}, options);
  ASSERT_FALSE(summary);
  EXPECT_EQ(summary.error().message, "recording sink: refused frame 7");
  EXPECT_EQ(record.frames, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(record.finished, 1);
  EXPECT_FALSE(record.complete);
  EXPECT_EQ(record.error, "recording sink: refused frame 7");
  const auto j = nlohmann::json::parse(slurp(dir / "out" / "summary.json"));
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_EQ(j["error"], "recording sink: refused frame 7");
  EXPECT_EQ(j["frames"], 7);
}

TEST(FrameSinks, AFactoryErrorIsTheRunsError) {
  const fs::path dir = write_trace("factory", 5);
  RunOptions options;
  options.replay_perception = (dir / "trace.jsonl").string();
  options.out_dir = (dir / "out").string();
  options.extra_sinks.push_back([]() -> Result<std::unique_ptr<FrameSink>> { return fail("no broker"); });
  auto summary = run_pipeline(Config{}, options);
  ASSERT_FALSE(summary);
  EXPECT_EQ(summary.error().message, "no broker");
}

}  // namespace
}  // namespace workzone
