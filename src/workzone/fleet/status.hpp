#pragma once
// `workzone fleet status`: each shard queued / running / done / failed, from squeue while its task lives
// and from the fleet folder (markers, failure records, locks) otherwise; and what is missing.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "workzone/core/result.hpp"
#include "workzone/fleet/fleet_dir.hpp"

namespace workzone::fleet {

struct ShardStatus {
  int index = 0;
  // "queued", "running" (squeue, or a video's lock is held), "done" (every video done or failed),
  // "failed" (its task ended with videos missing: cancelled, time limit, node lost), "not submitted".
  std::string state;
  std::string job;          // "<array job>_<index>" of its latest submission ("" if none)
  std::string queue_state;  // what squeue says of that task ("" when it is not queued)
  int videos = 0, done = 0, failed = 0, missing = 0, running = 0;
};

struct FleetStatus {
  int videos = 0, done = 0, failed = 0, missing = 0, running = 0;
  std::vector<ShardStatus> shards;
  std::map<std::string, VideoStatus> by_video;
  int latest_submission = -1;
  std::string merge_job, merge_state;  // latest Slurm submission's merge job and its squeue state
  std::string queue_note;              // why the queue was not consulted ("" when it was)
  nlohmann::json to_json(const Plan& plan) const;
};

Result<FleetStatus> fleet_status_report(const FleetDir& dir);

}  // namespace workzone::fleet
