#include "workzone/fleet/submit.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "workzone/fleet/files.hpp"
#include "workzone/fleet/process.hpp"
#include "workzone/fleet/slurm.hpp"

namespace workzone::fleet {
namespace fs = std::filesystem;

namespace {

const char* const kSpeedModes[] = {"auto", "sync", "async", "emulate", "off"};

/// The settings this submission runs with: an earlier submission's, or the options' (defaults for the
/// rest). Nothing is written here.
Result<std::pair<RunSettings, bool>> resolve_settings(const FleetDir& dir, const SubmitOptions& o) {
  std::optional<std::string> config_text;
  if (o.config_path) {
    config_text = read_text_file(*o.config_path);
    if (!config_text) return fail(*o.config_path + ": cannot read config");
    if (auto c = parse_config(*config_text, *o.config_path); !c) return tl::unexpected(c.error());
  }
  if (o.speed_mode && std::none_of(std::begin(kSpeedModes), std::end(kSpeedModes),
                                   [&](const char* m) { return *o.speed_mode == m; }))
    return fail("speed mode must be auto, sync, async, emulate or off, got '" + *o.speed_mode + "'");
  if (o.stride && *o.stride < 1) return fail("--stride must be >= 1");
  auto existing = read_settings(dir);
  if (!existing) return tl::unexpected(existing.error());
  if (*existing) {
    const RunSettings& s = **existing;
    const std::string why =
        " differs from the one this fleet was first submitted with; every video of a fleet runs with the "
        "same "
        "settings (see " +
        dir.settings() + "): plan into a new folder to use other ones";
    if (o.config_path && config_text != s.config_yaml) return fail("--config " + *o.config_path + why);
    if (o.speed_mode && *o.speed_mode != s.speed_mode) return fail("--speed-mode " + *o.speed_mode + why);
    if (o.stride && *o.stride != s.stride) return fail("--stride " + std::to_string(*o.stride) + why);
    return std::pair<RunSettings, bool>(s, false);
  }
  RunSettings s;
  s.config_yaml = config_text;
  if (o.config_path) s.config_source = fs::absolute(*o.config_path).string();
  s.speed_mode = o.speed_mode.value_or("auto");
  s.stride = o.stride.value_or(1);
  return std::pair<RunSettings, bool>(s, true);
}

/// An earlier Slurm submission whose jobs are still queued or running.
Result<std::optional<std::string>> active_submission(const FleetDir& dir) {
  const auto submissions = read_submissions(dir);
  std::set<std::string> jobs;
  for (const auto& [k, s] : submissions) {
    for (const char* key : {"array_job", "merge_job"})
      if (s.contains(key) && s[key].is_string()) jobs.insert(s[key].get<std::string>());
  }
  if (jobs.empty()) return std::optional<std::string>();
  auto queued = queued_jobs();
  if (!queued) return tl::unexpected(queued.error());
  for (const auto& [key, job] : *queued)
    if (jobs.count(job.job)) return std::optional<std::string>(job.job);
  return std::optional<std::string>();
}

Result<int> new_submission_dir(const FleetDir& dir) {
  std::error_code ec;
  fs::create_directories(dir.submissions(), ec);
  if (ec) return fail(dir.submissions() + ": cannot create folder: " + ec.message());
  const auto existing = read_submissions(dir);
  int k = existing.empty() ? 1 : existing.rbegin()->first + 1;
  for (;; ++k) {
    if (fs::exists(dir.submission(k), ec)) continue;
    if (fs::create_directory(dir.submission(k), ec)) break;
    if (ec) return fail(dir.submission(k) + ": cannot create folder: " + ec.message());
  }
  fs::create_directories(fs::path(dir.submission(k)) / "logs", ec);
  return k;
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

Status write_script(const std::string& path, const std::string& comment, const std::string& command) {
  if (auto st = write_file_atomic(path, "#!/bin/sh\n# " + comment + "\nexec " + command + "\n"); !st)
    return st;
  chmod(path.c_str(), 0755);
  return {};
}

std::vector<std::string> common_sbatch_args(const SlurmOptions& s) {
  std::vector<std::string> args;
  if (!s.working_dir.empty()) args.push_back("--chdir=" + s.working_dir);
  if (!s.partition.empty()) args.push_back("--partition=" + s.partition);
  if (!s.time_limit.empty()) args.push_back("--time=" + s.time_limit);
  args.insert(args.end(), s.extra_args.begin(), s.extra_args.end());
  return args;
}

}  // namespace

Result<SubmitResult> submit(const FleetDir& dir, const SubmitOptions& options,
                            const OutcomeCallback& on_outcome) {
  auto plan = read_plan(dir.root);
  if (!plan) return tl::unexpected(plan.error());
  auto resolved = resolve_settings(dir, options);
  if (!resolved) return tl::unexpected(resolved.error());
  const auto& [settings, first_submission] = *resolved;
  const SlurmOptions& so = options.slurm_options;
  if (options.slurm) {
    if (!program_available("sbatch"))
      return fail("sbatch is not installed here (use --local to run without Slurm)");
    if (so.workzone_binary.empty() || !fs::path(so.workzone_binary).is_absolute())
      return fail("the tasks need the absolute path of the workzone program");
    if (so.cpus_per_task < 1) return fail("--cpus-per-task must be >= 1");
  }
  if (program_available("squeue")) {
    auto active = active_submission(dir);
    // Locally the video locks keep runners apart, so an unreachable controller does not stop --local.
    if (!active && options.slurm) return tl::unexpected(active.error());
    if (active && *active)
      return fail(dir.root + ": an earlier submission still has job " + **active +
                  " queued or running; wait for it (workzone fleet status) or scancel it, then submit again");
  }
  if (first_submission) {
    if (auto st = write_settings(dir, settings); !st) return tl::unexpected(st.error());
  }

  const auto states = fleet_status(dir, *plan, settings.identity());
  SubmitResult result;
  std::set<int> shards;
  for (const auto& s : plan->shards) {
    for (const auto& id : s.videos) {
      const VideoStatus& st = states.at(id);
      if (st.state == VideoState::kMissing || (st.state == VideoState::kFailed && options.retry_failed)) {
        result.videos.push_back(id);
        shards.insert(s.index);
      }
    }
  }
  std::sort(result.videos.begin(), result.videos.end());
  if (result.videos.empty()) {
    auto merged = merge_fleet(dir, options.merge);
    if (!merged) return tl::unexpected(merged.error());
    result.merged = std::move(*merged);
    return result;
  }

  auto k = new_submission_dir(dir);
  if (!k) return tl::unexpected(k.error());
  result.submission = *k;
  const std::string sub_dir = dir.submission(*k);
  const std::string record_path = (fs::path(sub_dir) / "submission.json").string();
  nlohmann::json record = {{"submission", *k},
                           {"mode", options.slurm ? "slurm" : "local"},
                           {"retry_failed", options.retry_failed},
                           {"settings", settings.identity()},
                           {"videos", result.videos},
                           {"created_utc", utc_now()}};
  if (!options.slurm) {
    record["jobs"] = options.jobs;
    if (auto st = write_json_atomic(record_path, record); !st) return tl::unexpected(st.error());
    auto outcomes =
        run_videos_locally(dir, *plan, result.videos, *k, options.retry_failed, options.jobs, on_outcome);
    if (!outcomes) return tl::unexpected(outcomes.error());
    result.outcomes = std::move(*outcomes);
    auto merged = merge_fleet(dir, options.merge);
    if (!merged) return tl::unexpected(merged.error());
    result.merged = std::move(*merged);
    record["finished_utc"] = utc_now();
    if (auto st = write_json_atomic(record_path, record); !st) return tl::unexpected(st.error());
    return result;
  }

  result.shards.assign(shards.begin(), shards.end());
  const std::string task_script = (fs::path(sub_dir) / "task.sh").string();
  const std::string merge_script = (fs::path(sub_dir) / "merge.sh").string();
  const std::string bin = shell_quote(so.workzone_binary), root = shell_quote(dir.root);
  if (auto st = write_script(task_script, "workzone fleet: one Slurm array task per shard of the plan",
                             bin + " fleet task " + root + " --submission " + std::to_string(*k) +
                                 " --shard \"$SLURM_ARRAY_TASK_ID\"");
      !st)
    return tl::unexpected(st.error());
  if (auto st = write_script(merge_script, "workzone fleet: the merge, after every task of the array",
                             bin + " fleet merge " + root);
      !st)
    return tl::unexpected(st.error());
  const std::string logs = (fs::path(sub_dir) / "logs").string();
  std::vector<std::string> array_args = common_sbatch_args(so);
  array_args.push_back("--job-name=" + so.job_name);
  array_args.push_back("--array=" + array_ranges(result.shards) +
                       (so.max_running > 0 ? "%" + std::to_string(so.max_running) : ""));
  array_args.push_back("--cpus-per-task=" + std::to_string(so.cpus_per_task));
  array_args.push_back("--output=" + logs + "/task-%A_%a.out");
  record["shards"] = result.shards;
  record["sbatch_array"] = array_args;
  if (auto st = write_json_atomic(record_path, record); !st) return tl::unexpected(st.error());
  auto array_job = sbatch(array_args, task_script);
  if (!array_job) {
    std::error_code ec;
    fs::remove_all(sub_dir, ec);  // nothing was submitted
    return tl::unexpected(array_job.error());
  }
  result.array_job = *array_job;
  record["array_job"] = *array_job;
  std::vector<std::string> merge_args = common_sbatch_args(so);
  merge_args.push_back("--job-name=" + so.job_name + "-merge");
  merge_args.push_back("--dependency=afterany:" + *array_job);
  merge_args.push_back("--cpus-per-task=1");
  merge_args.push_back("--output=" + logs + "/merge-%j.out");
  record["sbatch_merge"] = merge_args;
  auto merge_job = sbatch(merge_args, merge_script);
  if (merge_job) {
    result.merge_job = *merge_job;
    record["merge_job"] = *merge_job;
  }
  if (auto st = write_json_atomic(record_path, record); !st) return tl::unexpected(st.error());
  if (!merge_job)
    return fail(merge_job.error().message + " (the task array " + *array_job +
                " is submitted; run `workzone fleet merge " + dir.root + "` once it has finished)");
  return result;
}

}  // namespace workzone::fleet
