// `workzone fleet` without a scheduler: the plan (shards, ids, checksums, ground truth), the per-video
// step (markers, locks, interrupted and changed videos, failures kept to their entry), the local
// submission and resubmission, and the merge (summary, eval, the feed's place). The Slurm path is
// tested end to end by slurm_end_to_end.sh.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "workzone/fleet/checksum.hpp"
#include "workzone/fleet/fleet_dir.hpp"
#include "workzone/fleet/merge.hpp"
#include "workzone/fleet/plan.hpp"
#include "workzone/fleet/slurm.hpp"
#include "workzone/fleet/status.hpp"
#include "workzone/fleet/submit.hpp"
#include "workzone/fleet/task.hpp"
#include "workzone/synth/synth.hpp"

namespace workzone::fleet {
namespace {
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("workzone_fleet_test_" + std::to_string(getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json json_of(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }

/// A small synthetic drive (20 frames at 10 fps) as `workzone synth` writes it: drive.mp4 and its
/// ground_truth.json keyed "drive.mp4".
void write_drive(const fs::path& dir, std::uint32_t seed, double seconds = 2.0) {
  synth::SynthConfig c;
  c.scenario = *synth::scenario_preset("short", seed);
  c.scenario.duration_s = seconds;
  c.width = 160;
  c.height = 96;
  c.fps = 10.0;
  auto s = synth::run_synth(c, dir.string());
  ASSERT_TRUE(s.has_value()) << s.error().message;
}

VideoEntry entry(const std::string& id, double seconds) {
  VideoEntry v;
  v.id = id;
  v.duration_s = seconds;
  return v;
}

/// drives/{a,b}/drive.mp4 (synth, with ground truth) and drives/broken.mp4 (not a video).
fs::path make_archive(const fs::path& root) {
  write_drive(root / "drives" / "a", 1);
  write_drive(root / "drives" / "b", 2);
  std::ofstream(root / "drives" / "broken.mp4") << "not a video";
  return root / "drives";
}

Plan plan_archive(const fs::path& root, const std::string& out, int shards = 2) {
  PlanOptions o;
  o.input = (root / "drives").string();
  o.out_dir = (root / out).string();
  o.shards = shards;
  auto plan = create_plan(o);
  EXPECT_TRUE(plan.has_value()) << (plan ? "" : plan.error().message);
  return plan ? *plan : Plan{};
}

SubmitOptions local_options() {
  SubmitOptions o;
  o.slurm = false;
  o.speed_mode = "off";
  o.jobs = 2;
  return o;
}

std::map<std::string, int> completions(const FleetDir& dir) {
  std::map<std::string, int> count;
  std::ifstream in(dir.completions_log());
  std::string line;
  while (std::getline(in, line)) ++count[nlohmann::json::parse(line).at("video").get<std::string>()];
  return count;
}

TEST(FleetShards, LongestFirstGoesToTheLightestShard) {
  const std::vector<VideoEntry> videos = {entry("a", 10), entry("b", 9), entry("c", 8),
                                          entry("d", 3),  entry("e", 2), entry("f", 1)};
  const auto shards = split_into_shards(videos, 2);
  ASSERT_EQ(shards.size(), 2U);
  // a -> 0 (10); b -> 1 (9); c -> 1 (17); d -> 0 (13); e -> 0 (15); f -> 0 (16).
  EXPECT_EQ(shards[0].videos, (std::vector<std::string>{"a", "d", "e", "f"}));
  EXPECT_EQ(shards[1].videos, (std::vector<std::string>{"b", "c"}));
  EXPECT_DOUBLE_EQ(shards[0].duration_s, 16.0);
  EXPECT_DOUBLE_EQ(shards[1].duration_s, 17.0);
}

TEST(FleetShards, TiesGoToTheLowestIndexAndNeverMoreShardsThanVideos) {
  const std::vector<VideoEntry> same = {entry("c", 5), entry("a", 5), entry("b", 5)};
  const auto three = split_into_shards(same, 3);
  ASSERT_EQ(three.size(), 3U);
  EXPECT_EQ(three[0].videos, std::vector<std::string>{"a"});  // equal durations in id order
  EXPECT_EQ(three[1].videos, std::vector<std::string>{"b"});
  EXPECT_EQ(three[2].videos, std::vector<std::string>{"c"});
  EXPECT_EQ(split_into_shards(same, 7).size(), 3U);
  const auto one = split_into_shards(same, 0);
  ASSERT_EQ(one.size(), 1U);
  EXPECT_EQ(one[0].videos, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_DOUBLE_EQ(one[0].duration_s, 15.0);
}

TEST(FleetPlan, IdsAreTheRelativePathWithoutExtension) {
  EXPECT_EQ(video_id("a.mp4"), "a");
  EXPECT_EQ(video_id("d01/drive.mp4"), "d01__drive");
  EXPECT_EQ(video_id("/data/x/y.mkv"), "data__x__y");
  EXPECT_EQ(video_id("v1.2.mp4"), "v1.2");
}

TEST(FleetSlurm, ArrayIndicesAsRanges) {
  EXPECT_EQ(array_ranges({0, 1, 2, 3, 5, 7, 8}), "0-3,5,7-8");
  EXPECT_EQ(array_ranges({4}), "4");
  EXPECT_EQ(array_ranges({1, 3}), "1,3");
  EXPECT_EQ(array_ranges({}), "");
}

TEST(FleetPlan, FolderWithGroundTruthABrokenVideoAndThingsThatAreNotInput) {
  const fs::path root = scratch("plan");
  make_archive(root);
  write_drive(root / "drives" / ".hidden", 3);  // hidden folders are skipped
  std::ofstream(root / "drives" / "notes.txt") << "not listed";
  const Plan plan = plan_archive(root, "fleet");
  ASSERT_EQ(plan.videos.size(), 3U);
  EXPECT_EQ(plan.videos[0].id, "a__drive");
  EXPECT_EQ(plan.videos[1].id, "b__drive");
  EXPECT_EQ(plan.videos[2].id, "broken");
  const VideoEntry& a = plan.videos[0];
  EXPECT_EQ(a.name, "a/drive.mp4");
  EXPECT_EQ(a.frames, 20);
  EXPECT_DOUBLE_EQ(a.fps, 10.0);
  EXPECT_DOUBLE_EQ(a.duration_s, 2.0);
  EXPECT_EQ(a.size_bytes, fs::file_size(root / "drives" / "a" / "drive.mp4"));
  EXPECT_EQ(a.sha256, *sha256_file((root / "drives" / "a" / "drive.mp4").string()));
  EXPECT_EQ(a.sha256.size(), 64U);
  EXPECT_TRUE(a.probe_error.empty());
  EXPECT_TRUE(a.ground_truth);
  const VideoEntry& broken = plan.videos[2];
  EXPECT_NE(broken.probe_error.find("broken.mp4"), std::string::npos) << broken.probe_error;
  EXPECT_FALSE(broken.ground_truth);
  EXPECT_EQ(broken.size_bytes, 11U);

  const auto gt = json_of(root / "fleet" / "ground_truth.json");
  ASSERT_EQ(gt.size(), 2U);
  EXPECT_EQ(gt.at("a__drive.mp4"), json_of(root / "drives" / "a" / "ground_truth.json").at("drive.mp4"));
  EXPECT_TRUE(gt.contains("b__drive.mp4"));

  // Every video in exactly one shard.
  std::map<std::string, int> seen;
  for (const auto& s : plan.shards)
    for (const auto& id : s.videos) ++seen[id];
  EXPECT_EQ(seen, (std::map<std::string, int>{{"a__drive", 1}, {"b__drive", 1}, {"broken", 1}}));

  // The same plan again keeps the folder; another plan into it is refused.
  const std::string before = slurp(root / "fleet" / "plan.json");
  plan_archive(root, "fleet");
  EXPECT_EQ(slurp(root / "fleet" / "plan.json"), before);
  PlanOptions other;
  other.input = (root / "drives").string();
  other.out_dir = (root / "fleet").string();
  other.shards = 1;
  auto refused = create_plan(other);
  ASSERT_FALSE(refused.has_value());
  EXPECT_NE(refused.error().message.find("different plan"), std::string::npos) << refused.error().message;

  auto read = read_plan((root / "fleet").string());
  ASSERT_TRUE(read.has_value()) << read.error().message;
  EXPECT_EQ(plan_to_json(*read), plan_to_json(plan));
}

TEST(FleetPlan, ManifestListsVideosRelativeToItself) {
  const fs::path root = scratch("manifest");
  make_archive(root);
  std::ofstream(root / "drives" / "list.txt") << "# two drives\nb/drive.mp4\n\n  a/drive.mp4  \n";
  PlanOptions o;
  o.input = (root / "drives" / "list.txt").string();
  o.out_dir = (root / "fleet").string();
  auto plan = create_plan(o);
  ASSERT_TRUE(plan.has_value()) << plan.error().message;
  ASSERT_EQ(plan->videos.size(), 2U);
  EXPECT_EQ(plan->videos[0].path, (root / "drives" / "a" / "drive.mp4").string());
  EXPECT_EQ(plan->shards.size(), 2U);  // default: one shard per video

  std::ofstream(root / "drives" / "bad.txt") << "a/drive.mp4\nnotes.txt\n";
  o.input = (root / "drives" / "bad.txt").string();
  o.out_dir = (root / "fleet2").string();
  auto bad = create_plan(o);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("bad.txt:2"), std::string::npos) << bad.error().message;

  o.input = (root / "nothing-here").string();
  auto none = create_plan(o);
  ASSERT_FALSE(none.has_value());
  EXPECT_NE(none.error().message.find("nothing-here"), std::string::npos) << none.error().message;
}

TEST(FleetLocal, RunsEveryVideoFailsOnlyTheBrokenEntryAndMerges) {
  const fs::path root = scratch("local");
  make_archive(root);
  const Plan plan = plan_archive(root, "fleet");
  const FleetDir dir{(root / "fleet").string()};
  auto result = submit(dir, local_options());
  ASSERT_TRUE(result.has_value()) << result.error().message;
  EXPECT_EQ(result->submission, 1);
  EXPECT_EQ(result->videos, (std::vector<std::string>{"a__drive", "b__drive", "broken"}));
  ASSERT_TRUE(result->merged.has_value());
  EXPECT_EQ(result->merged->done, 2);
  EXPECT_EQ(result->merged->failed, 1);
  EXPECT_EQ(result->merged->missing, 0);

  const auto summary = json_of(dir.batch_summary());
  EXPECT_EQ(summary["counts"], (nlohmann::json{{"done", 2}, {"failed", 1}, {"missing", 0}}));
  ASSERT_EQ(summary["failed"].size(), 1U);
  EXPECT_EQ(summary["failed"][0]["video"], "broken");
  EXPECT_NE(summary["failed"][0]["reason"].get<std::string>().find("broken.mp4"), std::string::npos);
  EXPECT_EQ(summary["done"][0]["frames"], 20);
  EXPECT_TRUE(summary["eval"]["ran"].get<bool>());
  EXPECT_EQ(summary["eval"]["videos_evaluated"], 2);
  EXPECT_TRUE(summary["eval"]["summary"].contains("frame_accuracy_mean"));
  EXPECT_EQ(json_of(fs::path(dir.eval()) / "metrics.json")["summary"]["videos_evaluated"], 2.0);
  EXPECT_FALSE(summary["feed"]["built"].get<bool>());
  EXPECT_NE(summary["feed"]["reason"].get<std::string>().find("wzdx"), std::string::npos);

  for (const char* id : {"a__drive", "b__drive"}) {
    EXPECT_TRUE(fs::is_regular_file(fs::path(dir.run(id)) / "timeline.csv")) << id;
    const auto marker = json_of(dir.marker(id));
    EXPECT_EQ(marker["sha256"], plan.find(id)->sha256);
    EXPECT_EQ(marker["frames"], 20);
    EXPECT_EQ(marker["by"]["job"], "local");
    EXPECT_TRUE(json_of(fs::path(dir.run(id)) / "summary.json")["complete"].get<bool>());
  }
  EXPECT_FALSE(fs::exists(dir.run("broken")));
  EXPECT_TRUE(fs::is_regular_file(dir.failed("broken")));
  EXPECT_TRUE(fs::is_empty(fs::path(dir.root) / "work"));
  EXPECT_EQ(completions(dir), (std::map<std::string, int>{{"a__drive", 1}, {"b__drive", 1}}));

  // Nothing missing: a resubmission runs nothing, and --retry-failed only the failed entry.
  auto again = submit(dir, local_options());
  ASSERT_TRUE(again.has_value()) << again.error().message;
  EXPECT_EQ(again->submission, -1);
  EXPECT_TRUE(again->videos.empty());
  SubmitOptions retry = local_options();
  retry.retry_failed = true;
  auto retried = submit(dir, retry);
  ASSERT_TRUE(retried.has_value()) << retried.error().message;
  EXPECT_EQ(retried->videos, std::vector<std::string>{"broken"});
  EXPECT_EQ(retried->merged->failed, 1);
  EXPECT_EQ(completions(dir), (std::map<std::string, int>{{"a__drive", 1}, {"b__drive", 1}}));
}

TEST(FleetLocal, InterruptedAndHalfWrittenRunsAreRedoneAndNothingElse) {
  const fs::path root = scratch("resume");
  make_archive(root);
  const Plan plan = plan_archive(root, "fleet");
  const FleetDir dir{(root / "fleet").string()};
  // A killed task left a run of a__drive in work/: it does not count, and is discarded when redone.
  const fs::path left = fs::path(dir.work("a__drive")) / "node7.4242.0";
  fs::create_directories(left);
  std::ofstream(left / "timeline.csv") << "frame,time_sec,state\n0,0.0,OUTSIDE\n";
  auto settings_free = fleet_status_report(dir);
  ASSERT_TRUE(settings_free.has_value()) << settings_free.error().message;
  EXPECT_EQ(settings_free->by_video.at("a__drive").state, VideoState::kMissing);
  EXPECT_NE(settings_free->by_video.at("a__drive").reason.find("interrupted"), std::string::npos);
  EXPECT_EQ(settings_free->shards[0].state, "not submitted");

  ASSERT_TRUE(submit(dir, local_options()).has_value());
  EXPECT_FALSE(fs::exists(left));
  EXPECT_EQ(completions(dir), (std::map<std::string, int>{{"a__drive", 1}, {"b__drive", 1}}));
  const std::string timeline_a = slurp(fs::path(dir.run("a__drive")) / "timeline.csv");

  // A marker cut short, and a summary that says the run did not complete: neither counts as done.
  std::ofstream(dir.marker("a__drive"), std::ios::trunc) << "{\"video\": \"a__dr";
  auto summary_b = json_of(fs::path(dir.run("b__drive")) / "summary.json");
  summary_b["complete"] = false;
  std::ofstream(fs::path(dir.run("b__drive")) / "summary.json", std::ios::trunc) << summary_b.dump();
  auto states = fleet_status_report(dir);
  ASSERT_TRUE(states.has_value());
  EXPECT_EQ(states->by_video.at("a__drive").state, VideoState::kMissing);
  EXPECT_EQ(states->by_video.at("b__drive").state, VideoState::kMissing);
  EXPECT_EQ(states->missing, 2);

  auto redo = submit(dir, local_options());
  ASSERT_TRUE(redo.has_value()) << redo.error().message;
  EXPECT_EQ(redo->videos, (std::vector<std::string>{"a__drive", "b__drive"}));  // not the failed one
  EXPECT_EQ(redo->merged->done, 2);
  EXPECT_EQ(slurp(fs::path(dir.run("a__drive")) / "timeline.csv"), timeline_a);
  EXPECT_EQ(json_of(dir.marker("a__drive"))["by"]["submission"], 2);
}

TEST(FleetLocal, AVideoChangedSincePlannedFailsItsEntryOnly) {
  const fs::path root = scratch("changed");
  make_archive(root);
  plan_archive(root, "fleet");
  std::ofstream(root / "drives" / "b" / "drive.mp4", std::ios::app) << "appended";
  const FleetDir dir{(root / "fleet").string()};
  auto result = submit(dir, local_options());
  ASSERT_TRUE(result.has_value()) << result.error().message;
  EXPECT_EQ(result->merged->done, 1);
  EXPECT_EQ(result->merged->failed, 2);
  const auto failure = json_of(dir.failed("b__drive"));
  EXPECT_NE(failure["reason"].get<std::string>().find("changed since it was planned"), std::string::npos)
      << failure["reason"];
  EXPECT_FALSE(fs::exists(dir.run("b__drive")));
}

TEST(FleetLock, AHeldLockMakesTheVideoRunningAndAnotherRunnerSkipsIt) {
  const fs::path root = scratch("lock");
  make_archive(root);
  const Plan plan = plan_archive(root, "fleet");
  const FleetDir dir{(root / "fleet").string()};
  RunSettings settings;
  settings.speed_mode = "off";
  ASSERT_TRUE(write_settings(dir, settings).has_value());
  const Config config;
  {
    auto lock = VideoLock::try_acquire(dir, "a__drive");
    ASSERT_TRUE(lock.has_value() && lock->has_value());
    auto second = VideoLock::try_acquire(dir, "a__drive");
    ASSERT_TRUE(second.has_value());
    EXPECT_FALSE(second->has_value());
    EXPECT_TRUE(video_locked(dir, "a__drive"));
    EXPECT_EQ(video_status(dir, *plan.find("a__drive"), settings.identity()).state, VideoState::kRunning);
    VideoJob job{&dir, plan.find("a__drive"), &config, &settings, {}, false};
    EXPECT_EQ(process_video(job).outcome, Outcome::kBusy);
    EXPECT_FALSE(fs::exists(dir.run("a__drive")));
  }
  EXPECT_FALSE(video_locked(dir, "a__drive"));
  EXPECT_EQ(video_status(dir, *plan.find("a__drive"), settings.identity()).state, VideoState::kMissing);
  VideoJob job{&dir, plan.find("a__drive"), &config, &settings, {}, false};
  EXPECT_EQ(process_video(job).outcome, Outcome::kDone);
  EXPECT_EQ(process_video(job).outcome, Outcome::kAlreadyDone);
}

TEST(FleetSubmit, TheFirstSubmissionFixesTheSettings) {
  const fs::path root = scratch("settings");
  make_archive(root);
  plan_archive(root, "fleet");
  const FleetDir dir{(root / "fleet").string()};
  std::ofstream(root / "bad.yaml") << "no_such_key: 1\n";
  SubmitOptions bad = local_options();
  bad.config_path = (root / "bad.yaml").string();
  auto refused_config = submit(dir, bad);
  ASSERT_FALSE(refused_config.has_value());
  EXPECT_NE(refused_config.error().message.find("bad.yaml"), std::string::npos)
      << refused_config.error().message;
  EXPECT_FALSE(fs::exists(dir.settings()));  // nothing recorded for a refused submission

  ASSERT_TRUE(submit(dir, local_options()).has_value());
  SubmitOptions other = local_options();
  other.speed_mode = "sync";
  auto refused = submit(dir, other);
  ASSERT_FALSE(refused.has_value());
  EXPECT_NE(refused.error().message.find("differs"), std::string::npos) << refused.error().message;
  SubmitOptions unspecified;  // takes the recorded settings
  auto fine = submit(dir, unspecified);
  ASSERT_TRUE(fine.has_value()) << fine.error().message;
}

TEST(FleetLocal, OneWorkerOrTwoMergeToTheSameBytes) {
  const fs::path root = scratch("same");
  make_archive(root);
  plan_archive(root, "one");
  fs::create_directories(root / "two");
  fs::copy_file(root / "one" / "plan.json", root / "two" / "plan.json");
  fs::copy_file(root / "one" / "ground_truth.json", root / "two" / "ground_truth.json");
  SubmitOptions one = local_options(), two = local_options();
  one.jobs = 1;
  two.jobs = 2;
  ASSERT_TRUE(submit(FleetDir{(root / "one").string()}, one).has_value());
  ASSERT_TRUE(submit(FleetDir{(root / "two").string()}, two).has_value());
  for (const char* f :
       {"batch_summary.json", "eval/metrics.json", "runs/a__drive/timeline.csv", "runs/a__drive/events.jsonl",
        "runs/b__drive/timeline.csv", "runs/b__drive/events.jsonl"}) {
    ASSERT_TRUE(fs::exists(root / "one" / f)) << f;
    EXPECT_EQ(slurp(root / "one" / f), slurp(root / "two" / f)) << f;
  }
}

TEST(FleetMerge, TheFeedIsBuiltFromTheRunsWithGpsOnly) {
  const fs::path root = scratch("feed");
  make_archive(root);
  plan_archive(root, "fleet");
  const FleetDir dir{(root / "fleet").string()};
  ASSERT_TRUE(submit(dir, local_options()).has_value());
  std::vector<std::string> given;
  MergeOptions options;
  options.feed = [&](const std::vector<std::string>& runs, const std::string& out) {
    given = runs;
    std::ofstream(out) << "{\"type\": \"FeatureCollection\"}\n";
    return FeedOutcome{true, ""};
  };
  auto no_gps = merge_fleet(dir, options);
  ASSERT_TRUE(no_gps.has_value()) << no_gps.error().message;
  EXPECT_TRUE(given.empty());
  EXPECT_FALSE(no_gps->summary["feed"]["built"].get<bool>());
  EXPECT_NE(no_gps->summary["feed"]["reason"].get<std::string>().find("GPS"), std::string::npos);

  // b's timeline gains positions, as `workzone run --gps` writes them.
  std::ofstream(fs::path(dir.run("b__drive")) / "timeline.csv", std::ios::trunc)
      << "frame,time_sec,state,lat,lon\n0,0.000000,OUTSIDE,,\n1,0.100000,OUTSIDE,42.360100,-71.058900\n";
  auto with_gps = merge_fleet(dir, options);
  ASSERT_TRUE(with_gps.has_value());
  EXPECT_EQ(given, std::vector<std::string>{dir.run("b__drive")});
  EXPECT_TRUE(with_gps->summary["feed"]["built"].get<bool>());
  EXPECT_EQ(with_gps->summary["feed"]["runs"], nlohmann::json::array({"b__drive"}));
  EXPECT_EQ(slurp(dir.feed()), "{\"type\": \"FeatureCollection\"}\n");
}

TEST(FleetMerge, RunHasGpsNeedsBothColumnsAndAPosition) {
  const fs::path root = scratch("gps");
  std::ofstream(root / "timeline.csv") << "frame,time_sec,state,lat,lon\n0,0.0,OUTSIDE,,\n";
  EXPECT_FALSE(run_has_gps(root.string()));
  std::ofstream(root / "timeline.csv", std::ios::trunc) << "frame,time_sec,state,lat\n0,0.0,OUTSIDE,42.1\n";
  EXPECT_FALSE(run_has_gps(root.string()));
  std::ofstream(root / "timeline.csv", std::ios::trunc) << "frame,lat,lon,state\n0,42.1,-71.2,OUTSIDE\n";
  EXPECT_TRUE(run_has_gps(root.string()));
  EXPECT_FALSE(run_has_gps((root / "absent").string()));
}

int run_cli(const std::string& args, std::string* output) {
  FILE* pipe = popen((std::string(WORKZONE_CLI_PATH) + " " + args + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) *output += buf.data();
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(FleetCli, PlanSubmitLocalAndStatus) {
  const fs::path root = scratch("cli");
  make_archive(root);
  std::string out;
  EXPECT_EQ(run_cli("fleet plan --input " + (root / "drives").string() + " --out " +
                        (root / "fleet").string() + " --shards 2",
                    &out),
            0)
      << out;
  EXPECT_NE(out.find("3 videos"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run_cli("fleet submit " + (root / "fleet").string(), &out), 2) << out;
  EXPECT_NE(out.find("--slurm or --local"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run_cli("fleet submit --local --speed-mode off " + (root / "fleet").string(), &out), 1) << out;
  EXPECT_NE(out.find("2 of 3 videos done, 1 failed, 0 missing"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run_cli("fleet status --json " + (root / "fleet").string(), &out), 0) << out;
  const auto status = nlohmann::json::parse(out);
  EXPECT_EQ(status["done"], 2);
  EXPECT_EQ(status["failed"], 1);
  for (const auto& s : status["shards"]) EXPECT_EQ(s["state"], "done");
  out.clear();
  EXPECT_EQ(run_cli("fleet status " + (root / "nowhere").string(), &out), 2) << out;
  EXPECT_NE(out.find("no plan.json"), std::string::npos) << out;
}

}  // namespace
}  // namespace workzone::fleet
