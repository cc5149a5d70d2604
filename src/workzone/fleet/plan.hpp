#pragma once
// `workzone fleet plan`: the manifest of an archive of drives (every video with its size, duration and
// checksum) split into shards of similar total duration, one scheduler task per shard.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "workzone/core/result.hpp"

namespace workzone::fleet {

struct VideoEntry {
  std::string id;    // its folder under runs/: the input-relative path, '/' -> "__", extension dropped
  std::string name;  // the input-relative path (manifest: as written), how the video is named to users
  std::string path;  // absolute path the tasks open
  std::uint64_t size_bytes = 0;
  double duration_s = 0.0;          // frames / fps from the container, or estimated (below)
  bool duration_estimated = false;  // unknown frame count: size / the plan's median bytes per second
  std::int64_t frames = -1;         // -1 when the container does not say
  double fps = 0.0;
  std::string sha256;         // of the file's bytes; a task refuses a video that no longer matches
  std::string probe_error;    // why the video did not open when planned ("" = it opened); its entry fails
  bool ground_truth = false;  // ground_truth.json of the fleet has it (key: eval_key())
  /// The key of this video in ground_truth.json and the eval: `workzone eval --pred DIR/runs` names a
  /// run `<id>/timeline.csv` as "<id>.mp4", so the fleet's eval equals that command's.
  std::string eval_key() const { return id + ".mp4"; }
};

struct Shard {
  int index = 0;
  std::vector<std::string> videos;  // ids, sorted
  double duration_s = 0.0;          // total
};

struct Plan {
  std::string input;               // what was planned (folder or manifest), absolute
  std::vector<VideoEntry> videos;  // sorted by id
  std::vector<Shard> shards;
  const VideoEntry* find(const std::string& id) const;
};

struct PlanOptions {
  std::string input;  // folder (searched recursively, hidden folders skipped) or manifest (one path a line)
  std::string out_dir;
  int shards = 0;            // 0: one shard per video, at most kMaxShards
  std::string ground_truth;  // annotations {video name: {state: [[start, end], ...]}}; "" = sidecars only
};

/// Slurm's default MaxArraySize is 1001 (indices 0..1000).
inline constexpr int kMaxShards = 1000;

/// Longest-first greedy: each video, longest first (ties by id), goes to the shard with the least total
/// duration so far (ties to the lowest index). Never more shards than videos; ids in a shard sorted.
std::vector<Shard> split_into_shards(const std::vector<VideoEntry>& videos, int shards);

/// The id of an input-relative path: "d01/drive.mp4" -> "d01__drive".
std::string video_id(const std::string& relative_path);

/// Plans `options.input` into options.out_dir: writes plan.json and, when any video has annotations (from
/// options.ground_truth, or a `ground_truth.json` next to the video keyed by its file name, as `workzone
/// synth` writes), ground_truth.json keyed by eval_key(). An existing identical plan is kept; a different
/// one is an error (its runs belong to it).
Result<Plan> create_plan(const PlanOptions& options);

nlohmann::json plan_to_json(const Plan& plan);
Result<Plan> plan_from_json(const nlohmann::json& j, const std::string& source);
/// DIR/plan.json.
Result<Plan> read_plan(const std::string& fleet_dir);

}  // namespace workzone::fleet
