#include "workzone/fleet/task.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include <opencv2/core/utility.hpp>

#include "workzone/fleet/checksum.hpp"
#include "workzone/fleet/files.hpp"
#include "workzone/pipeline/batch.hpp"
#include "workzone/pipeline/runner.hpp"

namespace workzone::fleet {
namespace fs = std::filesystem;

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::kDone:
      return "done";
    case Outcome::kFailed:
      return "failed";
    case Outcome::kAlreadyDone:
      return "already done";
    case Outcome::kFailedBefore:
      return "failed before";
    case Outcome::kBusy:
      return "busy";
  }
  return "?";
}

namespace {

nlohmann::json who_json(const TaskIdentity& who) {
  nlohmann::json j = {{"submission", who.submission},
                      {"shard", who.shard},
                      {"job", who.job},
                      {"host", host_name()},
                      {"pid", getpid()}};
  if (!who.array_job.empty()) j["array_job"] = who.array_job;
  return j;
}

/// Records the failure (failed/<id>.json) and keeps what the run wrote in failed/<id>/.
VideoOutcome record_failure(const VideoJob& job, const std::string& reason, const std::string& attempt_dir) {
  const FleetDir& dir = *job.dir;
  const VideoEntry& v = *job.video;
  std::error_code ec;
  fs::create_directories(fs::path(dir.failed(v.id)).parent_path(), ec);
  if (!attempt_dir.empty() && fs::exists(attempt_dir, ec)) {
    fs::remove_all(dir.failed_run(v.id), ec);
    fs::rename(attempt_dir, dir.failed_run(v.id), ec);
    if (ec) fs::remove_all(attempt_dir, ec);
  }
  fs::remove(dir.work(v.id), ec);  // only when empty
  nlohmann::json record = {{"video", v.id},
                           {"name", v.name},
                           {"path", v.path},
                           {"reason", reason},
                           {"settings", job.settings->identity()},
                           {"by", who_json(job.who)},
                           {"time_utc", utc_now()}};
  VideoOutcome out{v.id, Outcome::kFailed, reason};
  if (auto st = write_json_atomic(dir.failed(v.id), record); !st)
    out.message += " (and " + st.error().message + ")";
  return out;
}

/// The input still is the video that was planned: same size, same checksum.
std::optional<std::string> changed_since_plan(const VideoEntry& v) {
  if (v.sha256.empty()) return v.probe_error.empty() ? "not readable when planned" : v.probe_error;
  std::error_code ec;
  if (!fs::is_regular_file(v.path, ec)) return v.path + ": no longer exists";
  if (fs::file_size(v.path, ec) != v.size_bytes)
    return v.path + ": its size changed since it was planned (plan again to process the new file)";
  auto sum = sha256_file(v.path);
  if (!sum) return sum.error().message;
  if (*sum != v.sha256)
    return v.path + ": its checksum changed since it was planned (plan again to process the new file)";
  return std::nullopt;
}

}  // namespace

VideoOutcome process_video(const VideoJob& job) {
  const FleetDir& dir = *job.dir;
  const VideoEntry& v = *job.video;
  auto lock = VideoLock::try_acquire(dir, v.id);
  if (!lock) return {v.id, Outcome::kFailed, lock.error().message};  // no lock, so no record either
  if (!*lock) return {v.id, Outcome::kBusy, "another runner holds its lock"};

  const std::string identity = job.settings->identity();
  const VideoStatus before = video_status(dir, v, identity, /*check_lock=*/false);
  if (before.state == VideoState::kDone) return {v.id, Outcome::kAlreadyDone, "complete"};
  if (before.state == VideoState::kFailed && !job.retry_failed)
    return {v.id, Outcome::kFailedBefore, before.reason};

  // Holding the lock, nobody else writes this video: what is left in work/<id>/ is from killed runs.
  std::error_code ec;
  std::string note;
  for (const auto& left : unfinished_runs(dir, v.id)) {
    fs::remove_all(left, ec);
    note = "discarded an interrupted run (" + fs::path(left).filename().string() + ")";
  }
  if (auto changed = changed_since_plan(v)) return record_failure(job, *changed, "");

  static std::atomic<unsigned> attempts{0};
  const std::string attempt = (fs::path(dir.work(v.id)) / (host_name() + "." + std::to_string(getpid()) +
                                                           "." + std::to_string(attempts++)))
                                  .string();
  fs::create_directories(attempt, ec);
  if (ec) return record_failure(job, attempt + ": cannot create folder: " + ec.message(), "");

  RunOptions run;
  run.input = v.path;
  run.out_dir = attempt;
  run.speed_mode = job.settings->speed_mode;
  run.stride = job.settings->stride;
  const std::string started = utc_now();
  const auto clock_start = std::chrono::steady_clock::now();
  auto summary = run_pipeline(*job.config, run);
  if (!summary) return record_failure(job, summary.error().message, attempt);
  if (!run_is_complete(attempt))
    return record_failure(job, "the run ended without a complete summary.json", attempt);

  nlohmann::json marker = {
      {"video", v.id},
      {"name", v.name},
      {"sha256", v.sha256},
      {"settings", identity},
      {"frames", summary->frames},
      {"by", who_json(job.who)},
      {"started_utc", started},
      {"finished_utc", utc_now()},
      {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count()}};
  if (auto st = write_json_atomic((fs::path(attempt) / "fleet_done.json").string(), marker); !st)
    return record_failure(job, st.error().message, attempt);
  // The one step that makes the run count: the whole folder appears under runs/ at once.
  fs::create_directories(dir.runs(), ec);
  fs::remove_all(dir.run(v.id), ec);  // a run of another plan or settings, never a valid one (checked above)
  fs::rename(attempt, dir.run(v.id), ec);
  if (ec)
    return record_failure(job, dir.run(v.id) + ": cannot move the finished run into place: " + ec.message(),
                          attempt);
  fs::remove(dir.failed(v.id), ec);
  fs::remove_all(dir.failed_run(v.id), ec);
  fs::remove(dir.work(v.id), ec);  // only when empty

  nlohmann::json line = {
      {"video", v.id}, {"by", who_json(job.who)}, {"finished_utc", marker["finished_utc"]}};
  VideoOutcome out{v.id, Outcome::kDone, note};
  if (auto st = append_line(dir.completions_log(), line.dump()); !st) out.message = st.error().message;
  return out;
}

namespace {
struct Loaded {
  Plan plan;
  RunSettings settings;
  Config config;
};

Result<Loaded> load_fleet(const FleetDir& dir) {
  auto plan = read_plan(dir.root);
  if (!plan) return tl::unexpected(plan.error());
  auto settings = read_settings(dir);
  if (!settings) return tl::unexpected(settings.error());
  if (!*settings) return fail(dir.settings() + ": missing (the fleet was never submitted)");
  auto config = settings_config(dir, **settings);
  if (!config) return tl::unexpected(config.error());
  return Loaded{std::move(*plan), std::move(**settings), std::move(*config)};
}

bool submission_retries_failed(const FleetDir& dir, int submission) {
  auto j = read_json_file((fs::path(dir.submission(submission)) / "submission.json").string());
  return j && j->is_object() && j->value("retry_failed", false);
}
}  // namespace

Result<std::vector<VideoOutcome>> run_shard(const FleetDir& dir, const ShardOptions& options,
                                            const OutcomeCallback& on_outcome) {
  auto fleet = load_fleet(dir);
  if (!fleet) return tl::unexpected(fleet.error());
  if (options.shard < 0 || options.shard >= static_cast<int>(fleet->plan.shards.size()))
    return fail(dir.plan() + ": no shard " + std::to_string(options.shard) + " (the plan has " +
                std::to_string(fleet->plan.shards.size()) + ")");
  if (options.opencv_threads > 0) cv::setNumThreads(options.opencv_threads);
  VideoJob job;
  job.dir = &dir;
  job.config = &fleet->config;
  job.settings = &fleet->settings;
  job.who = options.who;
  job.who.submission = options.submission;
  job.who.shard = options.shard;
  job.retry_failed = submission_retries_failed(dir, options.submission);
  std::vector<VideoOutcome> outcomes;
  for (const auto& id : fleet->plan.shards[static_cast<std::size_t>(options.shard)].videos) {
    job.video = fleet->plan.find(id);
    outcomes.push_back(process_video(job));
    if (on_outcome) on_outcome(outcomes.back());
  }
  return outcomes;
}

Result<std::vector<VideoOutcome>> run_videos_locally(const FleetDir& dir, const Plan& plan,
                                                     const std::vector<std::string>& ids, int submission,
                                                     bool retry_failed, int jobs,
                                                     const OutcomeCallback& on_outcome) {
  auto fleet = load_fleet(dir);
  if (!fleet) return tl::unexpected(fleet.error());
  std::map<std::string, int> shard_of;
  for (const auto& s : plan.shards)
    for (const auto& id : s.videos) shard_of[id] = s.index;
  std::vector<const VideoEntry*> todo;
  for (const auto& id : ids) {
    const VideoEntry* v = plan.find(id);
    if (!v) return fail(dir.plan() + ": no video " + id);
    todo.push_back(v);
  }
  // Longest first keeps the workers busy to the end.
  std::stable_sort(todo.begin(), todo.end(),
                   [](const VideoEntry* a, const VideoEntry* b) { return a->duration_s > b->duration_s; });
  std::vector<VideoOutcome> outcomes;
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t i = next++; i < todo.size(); i = next++) {
      VideoJob job;
      job.dir = &dir;
      job.video = todo[i];
      job.config = &fleet->config;
      job.settings = &fleet->settings;
      job.who.submission = submission;
      job.who.shard = shard_of.at(todo[i]->id);
      job.retry_failed = retry_failed;
      VideoOutcome o = process_video(job);
      std::lock_guard<std::mutex> guard(mutex);
      outcomes.push_back(o);
      if (on_outcome) on_outcome(o);
    }
  };
  std::vector<std::thread> threads;
  const int n = std::clamp(jobs, 1, std::max(1, static_cast<int>(todo.size())));
  for (int j = 0; j < n; ++j) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  std::sort(outcomes.begin(), outcomes.end(),
            [](const VideoOutcome& a, const VideoOutcome& b) { return a.id < b.id; });
  return outcomes;
}

}  // namespace workzone::fleet
