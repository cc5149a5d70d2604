#pragma once
// The fleet merge (the job that depends on the task array, or the end of `submit --local`): one
// batch_summary.json (done, failed with the reason, missing), one eval over every finished run when the
// plan has ground truth, and the WZDx feed of the runs that have GPS.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "workzone/core/result.hpp"
#include "workzone/fleet/fleet_dir.hpp"

namespace workzone::fleet {

struct FeedOutcome {
  bool built = false;
  std::string reason;  // why not, when not
};

/// Builds the WZDx feed of `run_dirs` into `out_path` (the `workzone wzdx` subcommand, when this build
/// has one). Empty: this build cannot build a feed.
using FeedBuilder =
    std::function<FeedOutcome(const std::vector<std::string>& run_dirs, const std::string& out_path)>;

struct MergeOptions {
  FeedBuilder feed;
};

struct MergeResult {
  int videos = 0;
  int done = 0;
  int failed = 0;
  int missing = 0;         // includes videos still running
  nlohmann::json summary;  // what batch_summary.json holds
};

/// Whether a finished run knows where the car was: its timeline.csv has lat and lon columns and at least
/// one row with a position (the GPS input of `workzone run`).
bool run_has_gps(const std::string& run_dir);

/// Writes DIR/batch_summary.json, DIR/eval/ (when DIR/ground_truth.json exists and a video with
/// annotations is done) and DIR/feed.geojson (when options.feed is set and a finished run has GPS). The
/// summary says which of eval and feed were made, and why not. Everything in it follows from the runs
/// and the plan alone (no times, hosts or job ids), so any way of running the same plan merges to the
/// same bytes.
Result<MergeResult> merge_fleet(const FleetDir& dir, const MergeOptions& options = {});

}  // namespace workzone::fleet
