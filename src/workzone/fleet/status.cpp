#include "workzone/fleet/status.hpp"

#include "workzone/fleet/process.hpp"
#include "workzone/fleet/slurm.hpp"

namespace workzone::fleet {

Result<FleetStatus> fleet_status_report(const FleetDir& dir) {
  auto plan = read_plan(dir.root);
  if (!plan) return tl::unexpected(plan.error());
  auto settings = read_settings(dir);
  if (!settings) return tl::unexpected(settings.error());
  // Before the first submission no run can match; the defaults' identity finds none.
  const std::string identity = *settings ? (*settings)->identity() : RunSettings{}.identity();
  FleetStatus out;
  out.by_video = fleet_status(dir, *plan, identity);

  const auto submissions = read_submissions(dir);
  std::map<int, std::string> shard_job;  // shard -> "<array job>_<shard>" of its latest Slurm submission
  std::map<int, bool> shard_submitted;
  for (const auto& [k, s] : submissions) {
    out.latest_submission = k;
    const bool slurm = s.value("mode", "") == "slurm";
    if (slurm && s.contains("merge_job")) out.merge_job = s["merge_job"].get<std::string>();
    if (slurm) {
      for (const auto& idx : s.value("shards", nlohmann::json::array())) {
        shard_submitted[idx.get<int>()] = true;
        if (s.contains("array_job"))
          shard_job[idx.get<int>()] =
              s["array_job"].get<std::string>() + "_" + std::to_string(idx.get<int>());
      }
    } else {
      for (const auto& sh : plan->shards) shard_submitted[sh.index] = true;
    }
  }
  std::map<std::string, QueuedJob> queue;
  if (!shard_job.empty()) {
    if (auto q = queued_jobs())
      queue = std::move(*q);
    else
      out.queue_note = q.error().message;
  }
  if (!out.merge_job.empty())
    if (const auto it = queue.find(out.merge_job); it != queue.end()) out.merge_state = it->second.state;

  out.videos = static_cast<int>(plan->videos.size());
  for (const auto& sh : plan->shards) {
    ShardStatus s;
    s.index = sh.index;
    s.videos = static_cast<int>(sh.videos.size());
    for (const auto& id : sh.videos) {
      switch (out.by_video.at(id).state) {
        case VideoState::kDone:
          ++s.done;
          break;
        case VideoState::kFailed:
          ++s.failed;
          break;
        case VideoState::kRunning:
          ++s.running;
          break;
        case VideoState::kMissing:
          ++s.missing;
          break;
      }
    }
    if (const auto it = shard_job.find(sh.index); it != shard_job.end()) {
      s.job = it->second;
      if (const auto q = queue.find(s.job); q != queue.end()) s.queue_state = q->second.state;
    }
    if (s.queue_state == "PENDING")
      s.state = "queued";
    else if (!s.queue_state.empty() || s.running > 0)
      s.state = "running";
    else if (s.missing == 0)
      s.state = "done";
    else if (shard_submitted.count(sh.index))
      s.state = "failed";
    else
      s.state = "not submitted";
    out.done += s.done;
    out.failed += s.failed;
    out.missing += s.missing;
    out.running += s.running;
    out.shards.push_back(s);
  }
  return out;
}

nlohmann::json FleetStatus::to_json(const Plan& plan) const {
  nlohmann::json shards_json = nlohmann::json::array();
  for (const auto& s : shards)
    shards_json.push_back({{"shard", s.index},
                           {"state", s.state},
                           {"job", s.job},
                           {"queue_state", s.queue_state},
                           {"videos", s.videos},
                           {"done", s.done},
                           {"failed", s.failed},
                           {"missing", s.missing},
                           {"running", s.running}});
  nlohmann::json videos_json = nlohmann::json::array();
  for (const auto& v : plan.videos) {
    const VideoStatus& st = by_video.at(v.id);
    nlohmann::json j = {{"video", v.id}, {"name", v.name}, {"state", to_string(st.state)}};
    if (!st.reason.empty() && st.state != VideoState::kDone) j["reason"] = st.reason;
    videos_json.push_back(std::move(j));
  }
  nlohmann::json j = {{"videos", this->videos},  {"done", done},
                      {"failed", failed},        {"missing", missing},
                      {"running", running},      {"shards", shards_json},
                      {"by_video", videos_json}, {"latest_submission", latest_submission}};
  if (!merge_job.empty()) j["merge"] = {{"job", merge_job}, {"queue_state", merge_state}};
  if (!queue_note.empty()) j["queue_note"] = queue_note;
  return j;
}

}  // namespace workzone::fleet
