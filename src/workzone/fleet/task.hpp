#pragma once
// One scheduler task: the videos of one shard, each run by the existing per-video runner into a work
// folder and renamed into runs/ whole once it is complete, so a killed task leaves nothing that looks
// finished. Videos already done are skipped, so a resubmission does exactly what is missing.
#include <functional>
#include <string>
#include <vector>

#include "workzone/core/result.hpp"
#include "workzone/fleet/fleet_dir.hpp"
#include "workzone/fleet/plan.hpp"

namespace workzone::fleet {

/// Who runs a video, recorded in its marker and in completions.log.
struct TaskIdentity {
  int submission = 0;
  int shard = 0;
  std::string job = "local";  // SLURM_JOB_ID of the task, or "local"
  std::string array_job;      // SLURM_ARRAY_JOB_ID ("" locally)
};

enum class Outcome {
  kDone,          // processed now, renamed into runs/
  kFailed,        // processed now and failed (failed/<id>.json says why)
  kAlreadyDone,   // complete from an earlier task
  kFailedBefore,  // failed in an earlier task, and failed entries are not retried
  kBusy,          // another runner holds its lock
};
const char* to_string(Outcome o);

struct VideoOutcome {
  std::string id;
  Outcome outcome = Outcome::kDone;
  std::string message;  // kFailed: the error; otherwise a short note
};

struct VideoJob {
  const FleetDir* dir = nullptr;
  const VideoEntry* video = nullptr;
  const Config* config = nullptr;
  const RunSettings* settings = nullptr;
  TaskIdentity who;
  bool retry_failed = false;
};

/// Runs one video under its lock. Never returns an error: every problem of the video is its outcome.
VideoOutcome process_video(const VideoJob& job);

using OutcomeCallback = std::function<void(const VideoOutcome&)>;

struct ShardOptions {
  int submission = 0;
  int shard = 0;
  TaskIdentity who;        // submission and shard are filled in from the fields above
  int opencv_threads = 0;  // > 0: cv::setNumThreads (a task uses the CPUs it was given, no more)
};

/// Runs shard `options.shard` of DIR as submission `options.submission` (its submission.json says
/// whether failed entries are retried). An error only when the fleet folder itself is unusable.
Result<std::vector<VideoOutcome>> run_shard(const FleetDir& dir, const ShardOptions& options,
                                            const OutcomeCallback& on_outcome = {});

/// Runs the given videos with `jobs` worker threads in this process (`fleet submit --local`), longest
/// first. An error only when the fleet folder itself is unusable.
Result<std::vector<VideoOutcome>> run_videos_locally(const FleetDir& dir, const Plan& plan,
                                                     const std::vector<std::string>& ids, int submission,
                                                     bool retry_failed, int jobs,
                                                     const OutcomeCallback& on_outcome = {});

}  // namespace workzone::fleet
