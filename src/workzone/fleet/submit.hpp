#pragma once
// `workzone fleet submit`: the videos of a plan that are not done yet, run either by Slurm (a job array,
// one task per shard that has work, and a merge job after it: afterany) or here in this process
// (--local, today's batch). Both run every video with the same settings through the same per-video
// step, so they produce the same runs and the same merge.
#include <optional>
#include <string>
#include <vector>

#include "workzone/core/result.hpp"
#include "workzone/fleet/fleet_dir.hpp"
#include "workzone/fleet/merge.hpp"
#include "workzone/fleet/task.hpp"

namespace workzone::fleet {

struct SlurmOptions {
  std::string partition;   // "" = the cluster's default
  std::string time_limit;  // per task, sbatch --time syntax; "" = the partition's
  int cpus_per_task = 1;
  int max_running = 0;  // > 0: at most this many tasks at once (--array=...%N)
  std::string job_name = "workzone-fleet";
  std::vector<std::string> extra_args;  // passed to both sbatch calls as they are (--account, --qos, ...)
  std::string workzone_binary;          // what the tasks run (absolute; on a cluster, on shared storage)
  std::string working_dir;              // the tasks' working directory (relative paths in the config)
};

struct SubmitOptions {
  bool slurm = false;  // false: --local
  // Run settings; given ones must match those of an earlier submission, absent ones take them.
  std::optional<std::string> config_path;
  std::optional<std::string> speed_mode;
  std::optional<int> stride;
  bool retry_failed = false;  // also run videos that failed before
  SlurmOptions slurm_options;
  int jobs = 2;        // --local: videos at once
  MergeOptions merge;  // --local and "nothing to do": the merge runs here
};

struct SubmitResult {
  int submission = -1;                 // -1: nothing to do, no submission made
  std::vector<std::string> videos;     // what it runs
  std::vector<int> shards;             // Slurm: the array's indices
  std::string array_job, merge_job;    // Slurm
  std::vector<VideoOutcome> outcomes;  // --local
  std::optional<MergeResult> merged;   // --local, or nothing to do
};

Result<SubmitResult> submit(const FleetDir& dir, const SubmitOptions& options,
                            const OutcomeCallback& on_outcome = {});

}  // namespace workzone::fleet
