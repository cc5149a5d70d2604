#pragma once
// The few Slurm commands the fleet uses (sbatch, squeue), run as programs with their arguments. Job
// state comes from squeue while a job lives and from the fleet folder afterwards: nothing needs
// accounting (sacct), which many clusters, and the single-node one of scripts/slurm_local.sh, lack.
#include <map>
#include <string>
#include <vector>

#include "workzone/core/result.hpp"

namespace workzone::fleet {

/// "0-3,5,7-8" for {0, 1, 2, 3, 5, 7, 8} (sorted, unique input): Slurm's --array syntax.
std::string array_ranges(const std::vector<int>& indices);

/// Runs `sbatch --parsable ARGS... SCRIPT` and returns the job id it prints.
Result<std::string> sbatch(const std::vector<std::string>& args, const std::string& script);

/// A job or array task squeue lists.
struct QueuedJob {
  std::string job;    // array job id, or the job id of a plain job
  std::string task;   // array task index ("" for a plain job)
  std::string state;  // PENDING, RUNNING, COMPLETING, ...
};

/// The caller's jobs in the queue (squeue --me -r), keyed by "job" or "job_task". An error when squeue
/// is absent or fails.
Result<std::map<std::string, QueuedJob>> queued_jobs();

}  // namespace workzone::fleet
