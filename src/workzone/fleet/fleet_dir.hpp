#pragma once
// The fleet folder: where the plan, the settings every task runs with, the finished runs, their markers
// and the scheduler files live, and what state each video is in. Everything a task or the merge needs is
// in this folder, so it works the same on one machine and on a cluster's shared file system.
//
//   plan.json, ground_truth.json        `fleet plan`
//   settings.json, config.yaml          the first `fleet submit`; every later one runs with the same
//   runs/<id>/                          a finished run, renamed into place whole (fleet_done.json inside)
//   work/<id>/<host>.<pid>.<n>/         a run in progress; left behind by a killed task, removed on retry
//   locks/<id>.lock                     flock(2) held while a video runs: one runner per video
//   failed/<id>.json, failed/<id>/      why the video failed (its entry, never its shard), its outputs
//   completions.log                     one line per run completed, for audits: who, when, where
//   submissions/<k>/                    submission k: submission.json, sbatch scripts, task logs
//   batch_summary.json, eval/, feed.geojson   the merge
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "workzone/config/config.hpp"
#include "workzone/core/result.hpp"
#include "workzone/fleet/plan.hpp"

namespace workzone::fleet {

struct FleetDir {
  std::string root;
  std::string plan() const;
  std::string ground_truth() const;
  std::string settings() const;
  std::string config() const;
  std::string runs() const;
  std::string run(const std::string& id) const;
  std::string marker(const std::string& id) const;  // runs/<id>/fleet_done.json
  std::string work(const std::string& id) const;    // work/<id>: its runs in progress
  std::string lock(const std::string& id) const;
  std::string failed(const std::string& id) const;      // failed/<id>.json
  std::string failed_run(const std::string& id) const;  // failed/<id>/: what the failed run wrote
  std::string completions_log() const;
  std::string submissions() const;
  std::string submission(int k) const;
  std::string batch_summary() const;
  std::string eval() const;
  std::string feed() const;
};

/// How every video of a fleet runs. Fixed by the first submission, so runs of different submissions are
/// comparable and a resubmission only adds what is missing.
struct RunSettings {
  std::optional<std::string> config_yaml;  // the --config file's text; none = the defaults
  std::string config_source;               // where it was read from (for people; not part of the identity)
  std::string speed_mode = "auto";         // as `workzone run --speed-mode`
  int stride = 1;
  /// SHA-256 of what determines the outputs (config text, speed mode, stride); markers carry it.
  std::string identity() const;
};

nlohmann::json settings_to_json(const RunSettings& s);
/// DIR/settings.json and DIR/config.yaml; nullopt when the fleet was never submitted.
Result<std::optional<RunSettings>> read_settings(const FleetDir& dir);
/// Writes them (atomically, config.yaml first).
Status write_settings(const FleetDir& dir, const RunSettings& s);
/// The Config the settings stand for (DIR/config.yaml validated, or the defaults).
Result<Config> settings_config(const FleetDir& dir, const RunSettings& s);

enum class VideoState {
  kDone,     // runs/<id> with a marker matching the plan's checksum and the settings, summary complete
  kFailed,   // failed/<id>.json for these settings and no finished run
  kRunning,  // its lock is held right now (by a task on this machine or, on a shared FS, elsewhere)
  kMissing,  // none of the above: never run, or interrupted (work/<id>/* left behind)
};
const char* to_string(VideoState s);

struct VideoStatus {
  VideoState state = VideoState::kMissing;
  std::string reason;      // failed: the error; missing: "not run yet" or "interrupted (...)"
  nlohmann::json marker;   // done: fleet_done.json
  nlohmann::json failure;  // failed: failed/<id>.json
};

/// The state of one video. Testing its lock never takes it (F_OFD_GETLK), so looking cannot make a task
/// skip a video; the holder of the lock passes check_lock = false (it would see its own lock).
VideoStatus video_status(const FleetDir& dir, const VideoEntry& video, const std::string& settings_identity,
                         bool check_lock = true);

/// The state of every video of the plan, by id.
std::map<std::string, VideoStatus> fleet_status(const FleetDir& dir, const Plan& plan,
                                                const std::string& settings_identity);

/// An exclusive open-file-description lock on locks/<id>.lock, released when the object goes (or the
/// process dies, so a killed task never leaves a video locked).
class VideoLock {
 public:
  /// nullopt when another runner holds it; an error when the lock file cannot be opened.
  static Result<std::optional<VideoLock>> try_acquire(const FleetDir& dir, const std::string& id);
  VideoLock(VideoLock&& other) noexcept;
  VideoLock& operator=(VideoLock&& other) noexcept;
  VideoLock(const VideoLock&) = delete;
  VideoLock& operator=(const VideoLock&) = delete;
  ~VideoLock();

 private:
  explicit VideoLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

/// Runs of the video started and never finished (work/<id>/*), sorted.
std::vector<std::string> unfinished_runs(const FleetDir& dir, const std::string& id);

/// Whether some runner holds the video's lock now.
bool video_locked(const FleetDir& dir, const std::string& id);

/// Submissions recorded in DIR/submissions, by number (submission.json of each).
std::map<int, nlohmann::json> read_submissions(const FleetDir& dir);

}  // namespace workzone::fleet
