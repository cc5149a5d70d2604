#include "workzone/fleet/merge.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "workzone/eval/dataset.hpp"
#include "workzone/eval/metrics.hpp"
#include "workzone/eval/report.hpp"
#include "workzone/fleet/files.hpp"

namespace workzone::fleet {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

/// Replaces `target` (a folder or file) by `staged` as one rename; the old one is removed first.
Status put_in_place(const std::string& staged, const std::string& target) {
  std::error_code ec;
  fs::remove_all(target, ec);
  fs::rename(staged, target, ec);
  if (ec) return fail(target + ": cannot move into place: " + ec.message());
  return {};
}

nlohmann::json run_eval(const FleetDir& dir, const Plan& plan,
                        const std::map<std::string, VideoStatus>& states) {
  std::error_code ec;
  int annotated = 0;
  for (const auto& v : plan.videos) annotated += v.ground_truth;
  if (annotated == 0 || !fs::exists(dir.ground_truth(), ec)) {
    fs::remove_all(dir.eval(), ec);
    return {{"ran", false}, {"reason", "the plan has no ground truth"}};
  }
  auto gt = eval::read_ground_truth(dir.ground_truth());
  if (!gt) return {{"ran", false}, {"reason", gt.error().message}};
  eval::Predictions preds;
  for (const auto& v : plan.videos) {
    if (!v.ground_truth || states.at(v.id).state != VideoState::kDone) continue;
    auto pred = eval::read_timeline_csv((fs::path(dir.run(v.id)) / "timeline.csv").string());
    if (!pred) return {{"ran", false}, {"reason", pred.error().message}};
    preds[v.eval_key()] = std::move(*pred);
  }
  if (preds.empty()) {
    fs::remove_all(dir.eval(), ec);
    return {{"ran", false}, {"reason", "no video with ground truth is done yet"}};
  }
  const eval::EvalOptions options;
  const eval::EvalReport report = eval::evaluate(*gt, preds, options);
  const std::string staged = dir.eval() + ".tmp." + std::to_string(getpid());
  fs::remove_all(staged, ec);
  if (auto st = eval::write_report(report, options, staged); !st)
    return {{"ran", false}, {"reason", st.error().message}};
  if (auto st = put_in_place(staged, dir.eval()); !st)
    return {{"ran", false}, {"reason", st.error().message}};
  // The headline figures (those `workzone eval` prints); eval/metrics.json has every one.
  nlohmann::json headline = nlohmann::json::object();
  const nlohmann::json all = eval::metrics_to_json(report.summary);
  for (const char* m :
       {"frame_accuracy", "macro_f1", "event_precision", "event_recall", "transition_precision",
        "transition_recall", "false_activations_per_hour", "flicker_per_min"}) {
    const std::string key = std::string(m) + "_mean";
    if (all.contains(key)) headline[key] = all[key];
  }
  return {{"ran", true},
          {"videos_with_ground_truth", annotated},
          {"videos_evaluated", preds.size()},
          {"metrics", "eval/metrics.json"},
          {"summary", headline}};
}

nlohmann::json build_feed(const FleetDir& dir, const Plan& plan,
                          const std::map<std::string, VideoStatus>& states, const FeedBuilder& feed) {
  std::vector<std::string> run_dirs, ids;
  for (const auto& v : plan.videos) {
    if (states.at(v.id).state == VideoState::kDone && run_has_gps(dir.run(v.id))) {
      run_dirs.push_back(dir.run(v.id));
      ids.push_back(v.id);
    }
  }
  std::error_code ec;
  const auto not_built = [&](const std::string& reason) {
    fs::remove(dir.feed(), ec);
    return nlohmann::json{{"built", false}, {"reason", reason}};
  };
  // The WZDx feed comes from `workzone wzdx --runs RUN_DIR... --out FILE` when this build has it.
  if (!feed) return not_built("this workzone has no `wzdx` subcommand, so the WZDx feed was not built");
  if (run_dirs.empty())
    return not_built(
        "no finished run has GPS positions (lat/lon in timeline.csv), so there is no feed to build");
  const std::string staged = dir.feed() + ".tmp." + std::to_string(getpid());
  const FeedOutcome outcome = feed(run_dirs, staged);
  if (!outcome.built) {
    fs::remove(staged, ec);
    return not_built(outcome.reason);
  }
  if (auto st = put_in_place(staged, dir.feed()); !st) return not_built(st.error().message);
  return {{"built", true}, {"path", "feed.geojson"}, {"runs", ids}};
}

}  // namespace

bool run_has_gps(const std::string& run_dir) {
  std::ifstream in(fs::path(run_dir) / "timeline.csv");
  std::string line;
  if (!in || !std::getline(in, line)) return false;
  const auto header = split_csv_line(line);
  std::size_t lat = header.size(), lon = header.size();
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "lat") lat = i;
    if (header[i] == "lon") lon = i;
  }
  if (lat == header.size() || lon == header.size()) return false;
  while (std::getline(in, line)) {
    const auto row = split_csv_line(line);
    if (row.size() > std::max(lat, lon) && !row[lat].empty() && !row[lon].empty()) return true;
  }
  return false;
}

Result<MergeResult> merge_fleet(const FleetDir& dir, const MergeOptions& options) {
  auto plan = read_plan(dir.root);
  if (!plan) return tl::unexpected(plan.error());
  auto settings = read_settings(dir);
  if (!settings) return tl::unexpected(settings.error());
  if (!*settings) return fail(dir.settings() + ": missing (the fleet was never submitted)");
  const std::string identity = (*settings)->identity();
  const auto states = fleet_status(dir, *plan, identity);

  std::map<std::string, int> shard_of;
  for (const auto& s : plan->shards)
    for (const auto& id : s.videos) shard_of[id] = s.index;
  MergeResult result;
  result.videos = static_cast<int>(plan->videos.size());
  nlohmann::json done = nlohmann::json::array(), failed = nlohmann::json::array(),
                 missing = nlohmann::json::array();
  for (const auto& v : plan->videos) {
    const VideoStatus& st = states.at(v.id);
    switch (st.state) {
      case VideoState::kDone:
        done.push_back({{"video", v.id},
                        {"name", v.name},
                        {"run", "runs/" + v.id},
                        {"frames", st.marker.value("frames", 0)}});
        break;
      case VideoState::kFailed:
        failed.push_back(
            {{"video", v.id}, {"name", v.name}, {"shard", shard_of.at(v.id)}, {"reason", st.reason}});
        break;
      case VideoState::kRunning:
      case VideoState::kMissing:
        missing.push_back(
            {{"video", v.id}, {"name", v.name}, {"shard", shard_of.at(v.id)}, {"reason", st.reason}});
        break;
    }
  }
  result.done = static_cast<int>(done.size());
  result.failed = static_cast<int>(failed.size());
  result.missing = static_cast<int>(missing.size());
  nlohmann::json summary = {
      {"format", "workzone-fleet-summary"},
      {"version", 1},
      {"videos", result.videos},
      {"shards", plan->shards.size()},
      {"settings", identity},
      {"counts", {{"done", result.done}, {"failed", result.failed}, {"missing", result.missing}}},
      {"done", done},
      {"failed", failed},
      {"missing", missing}};
  summary["eval"] = run_eval(dir, *plan, states);
  summary["feed"] = build_feed(dir, *plan, states, options.feed);
  if (auto st = write_json_atomic(dir.batch_summary(), summary); !st) return tl::unexpected(st.error());
  result.summary = std::move(summary);
  return result;
}

}  // namespace workzone::fleet
