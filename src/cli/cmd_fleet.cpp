// `workzone fleet`: an archive of drives planned into shards, run by Slurm (or here), merged into one
// summary, one eval and one feed. The logic is in workzone/fleet; this file only parses and prints.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "workzone/fleet/merge.hpp"
#include "workzone/fleet/plan.hpp"
#include "workzone/fleet/process.hpp"
#include "workzone/fleet/status.hpp"
#include "workzone/fleet/submit.hpp"
#include "workzone/fleet/task.hpp"

namespace workzone::cli {
namespace {
namespace fs = std::filesystem;
using namespace workzone::fleet;

std::string self_path() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

FleetDir fleet_dir(const std::string& path) {
  std::error_code ec;
  return FleetDir{fs::absolute(path, ec).lexically_normal().string()};
}

/// The merge's feed step: `workzone wzdx --runs RUN_DIR... --out FILE`, when this build has that
/// subcommand; otherwise no builder, and batch_summary.json says the feed was not built and why.
FeedBuilder wzdx_feed_builder(CLI::App* root) {
  const auto found = root->get_subcommands([](CLI::App* a) { return a->get_name() == "wzdx"; });
  if (found.empty()) return {};
  return [](const std::vector<std::string>& run_dirs, const std::string& out) -> FeedOutcome {
    std::vector<std::string> argv = {self_path(), "wzdx", "--runs"};
    argv.insert(argv.end(), run_dirs.begin(), run_dirs.end());
    argv.insert(argv.end(), {"--out", out});
    auto r = run_process(argv);
    if (!r) return {false, r.error().message};
    std::error_code ec;
    if (r->exit_code != 0 || !fs::exists(out, ec))
      return {false, "workzone wzdx failed (exit " + std::to_string(r->exit_code) + "): " + r->err};
    return {true, ""};
  };
}

void print_merge(const MergeResult& m, const FleetDir& dir) {
  std::cout << "merge: " << m.done << " of " << m.videos << " videos done, " << m.failed << " failed, "
            << m.missing << " missing -> " << dir.batch_summary() << "\n";
  const auto& eval = m.summary["eval"];
  if (eval.value("ran", false))
    std::cout << "eval: " << eval["videos_evaluated"] << " videos -> " << dir.eval() << "/metrics.json\n";
  const auto& feed = m.summary["feed"];
  if (feed.value("built", false))
    std::cout << "feed: " << dir.feed() << "\n";
  else
    std::cout << "feed: not built (" << feed.value("reason", "") << ")\n";
}

int merge_exit_code(const MergeResult& m) { return m.failed + m.missing == 0 ? 0 : 1; }

void add_plan(CLI::App& fleet) {
  auto o = std::make_shared<PlanOptions>();
  auto* cmd = fleet.add_subcommand(
      "plan", "Manifest of every video (size, duration, checksum) in shards of similar duration");
  cmd->add_option("--input,-i", o->input,
                  "Folder of videos (searched recursively) or manifest (one path a line)")
      ->required();
  cmd->add_option("--out,-o", o->out_dir, "Fleet folder to create (plan.json, later the runs and the merge)")
      ->required();
  cmd->add_option("--shards", o->shards,
                  "Number of shards = scheduler tasks (default: one per video, at most 1000)")
      ->check(CLI::Range(1, kMaxShards));
  cmd->add_option("--gt", o->ground_truth,
                  "Annotations {video name: {state: [[start, end], ...]}} for the eval (default: a "
                  "ground_truth.json beside a video, as `workzone synth` writes)");
  cmd->callback([o] {
    auto plan = create_plan(*o);
    if (!plan) {
      std::cerr << "workzone: " << plan.error().message << "\n";
      set_exit_code(2);
      return;
    }
    double total = 0;
    int annotated = 0;
    for (const auto& v : plan->videos) {
      total += v.duration_s;
      annotated += v.ground_truth;
    }
    std::printf("plan: %zu videos (%.1f s of video) in %zu shards -> %s/plan.json\n", plan->videos.size(),
                total, plan->shards.size(), o->out_dir.c_str());
    if (annotated) std::printf("plan: %d videos have ground truth (the merge runs one eval)\n", annotated);
    for (const auto& v : plan->videos)
      if (!v.probe_error.empty())
        std::printf("plan: %s does not open (%s); its entry will fail\n", v.name.c_str(),
                    v.probe_error.c_str());
  });
}

void add_submit(CLI::App& fleet, CLI::App* root) {
  struct Args {
    std::string dir;
    SubmitOptions options;
    bool slurm = false, local = false;
    std::string config, speed_mode;
    int stride = 0;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = fleet.add_subcommand(
      "submit", "Run what is not done yet: a Slurm job array and a merge job, or here (--local)");
  cmd->add_option("dir", a->dir, "Fleet folder (from `fleet plan`)")->required();
  auto* slurm = cmd->add_flag("--slurm", a->slurm,
                              "Submit to Slurm: one array task per shard with work, then the merge");
  auto* local = cmd->add_flag("--local", a->local, "Run here, no scheduler, then merge");
  slurm->excludes(local);
  cmd->add_option("--partition", a->options.slurm_options.partition,
                  "Slurm partition (default: the cluster's)");
  cmd->add_option("--time", a->options.slurm_options.time_limit, "Time limit of each task (sbatch --time)");
  cmd->add_option("--cpus-per-task", a->options.slurm_options.cpus_per_task, "CPUs of each task")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--max-running", a->options.slurm_options.max_running,
                  "At most this many tasks at once (0 = no limit)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--job-name", a->options.slurm_options.job_name, "Slurm job name")->capture_default_str();
  cmd->add_option(
      "--sbatch-arg", a->options.slurm_options.extra_args,
      "Extra sbatch argument for both jobs, as one word (repeatable), e.g. --sbatch-arg=--account=X");
  cmd->add_option(
      "--workzone", a->options.slurm_options.workzone_binary,
      "workzone program the tasks run (default: this one; on a cluster it must be on shared storage)");
  cmd->add_option("--config,-c", a->config,
                  "YAML config every video runs with (fixed by the first submission)");
  cmd->add_option("--speed-mode", a->speed_mode,
                  "As `workzone run --speed-mode` (default auto; fixed by the first submission)")
      ->check(CLI::IsMember({"auto", "async", "sync", "emulate", "off"}));
  cmd->add_option("--stride", a->stride,
                  "Process every k-th frame (default 1; fixed by the first submission)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--retry-failed", a->options.retry_failed, "Also run the videos that failed before");
  cmd->add_option("--jobs,-j", a->options.jobs, "--local: videos processed at once")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->callback([a, root] {
    if (!a->slurm && !a->local) {
      std::cerr << "workzone: fleet submit needs --slurm or --local\n";
      set_exit_code(2);
      return;
    }
    SubmitOptions o = a->options;
    o.slurm = a->slurm;
    if (!a->config.empty()) o.config_path = a->config;
    if (!a->speed_mode.empty()) o.speed_mode = a->speed_mode;
    if (a->stride > 0) o.stride = a->stride;
    if (o.slurm_options.workzone_binary.empty()) o.slurm_options.workzone_binary = self_path();
    std::error_code ec;
    o.slurm_options.working_dir = fs::current_path(ec).string();
    o.merge.feed = wzdx_feed_builder(root);
    const FleetDir dir = fleet_dir(a->dir);
    auto result = submit(dir, o, [](const VideoOutcome& v) {
      std::cerr << "[" << to_string(v.outcome) << "] " << v.id << (v.message.empty() ? "" : ": " + v.message)
                << "\n";
    });
    if (!result) {
      std::cerr << "workzone: " << result.error().message << "\n";
      set_exit_code(2);
      return;
    }
    if (result->submission < 0) {
      std::cout
          << "submit: nothing to do, every video is done or failed (--retry-failed runs the failed ones)\n";
      print_merge(*result->merged, dir);
      set_exit_code(merge_exit_code(*result->merged));
      return;
    }
    if (o.slurm) {
      std::cout << "submit: submission " << result->submission << ": job array " << result->array_job << " ("
                << result->shards.size() << " tasks, " << result->videos.size() << " videos), merge job "
                << result->merge_job << " (afterany:" << result->array_job << ")\n"
                << "submit: follow it with `workzone fleet status " << dir.root << "`\n";
      return;
    }
    std::cout << "submit: submission " << result->submission << " ran " << result->videos.size()
              << " videos here\n";
    print_merge(*result->merged, dir);
    set_exit_code(merge_exit_code(*result->merged));
  });
}

void add_status(CLI::App& fleet) {
  struct Args {
    std::string dir;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  auto* cmd =
      fleet.add_subcommand("status", "Per shard queued / running / done / failed, and what is missing");
  cmd->add_option("dir", a->dir, "Fleet folder")->required();
  cmd->add_flag("--json", a->json, "Print the status as JSON");
  cmd->callback([a] {
    const FleetDir dir = fleet_dir(a->dir);
    auto plan = read_plan(dir.root);
    auto st = plan ? fleet_status_report(dir) : tl::unexpected(plan.error());
    if (!st) {
      std::cerr << "workzone: " << st.error().message << "\n";
      set_exit_code(2);
      return;
    }
    if (a->json) {
      std::cout << st->to_json(*plan).dump(2) << "\n";
      return;
    }
    std::printf("fleet %s: %d videos in %zu shards: %d done, %d failed, %d running, %d missing\n",
                dir.root.c_str(), st->videos, st->shards.size(), st->done, st->failed, st->running,
                st->missing);
    if (!st->queue_note.empty()) std::printf("queue: not consulted (%s)\n", st->queue_note.c_str());
    for (const auto& s : st->shards)
      std::printf("shard %d: %-13s %d/%d done, %d failed, %d running, %d missing%s%s\n", s.index,
                  s.state.c_str(), s.done, s.videos, s.failed, s.running, s.missing,
                  s.job.empty() ? "" : "  job ", s.job.c_str());
    if (!st->merge_job.empty())
      std::printf(
          "merge job %s: %s\n", st->merge_job.c_str(),
          st->merge_state.empty() ? "not in the queue (ran or was cancelled)" : st->merge_state.c_str());
    for (const auto& v : plan->videos) {
      const VideoStatus& vs = st->by_video.at(v.id);
      if (vs.state == VideoState::kFailed || vs.state == VideoState::kMissing)
        std::printf("%s %s: %s\n", to_string(vs.state), v.id.c_str(), vs.reason.c_str());
    }
  });
}

void add_task(CLI::App& fleet) {
  struct Args {
    std::string dir;
    ShardOptions options;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = fleet.add_subcommand("task", "One shard's videos (what each Slurm array task runs)");
  cmd->add_option("dir", a->dir, "Fleet folder")->required();
  cmd->add_option("--submission", a->options.submission, "Submission number")->required();
  cmd->add_option("--shard", a->options.shard, "Shard index (SLURM_ARRAY_TASK_ID)")->required();
  cmd->callback([a] {
    ShardOptions o = a->options;
    if (const char* job = std::getenv("SLURM_JOB_ID")) o.who.job = job;
    if (const char* array = std::getenv("SLURM_ARRAY_JOB_ID")) o.who.array_job = array;
    // A task uses the CPUs it was given (clusters without cgroups would otherwise let it take more).
    if (const char* cpus = std::getenv("SLURM_CPUS_PER_TASK"))
      o.opencv_threads = std::max(1, std::atoi(cpus));
    const FleetDir dir = fleet_dir(a->dir);
    auto outcomes = run_shard(dir, o, [&](const VideoOutcome& v) {
      std::cout << "[shard " << o.shard << "] " << v.id << ": " << to_string(v.outcome)
                << (v.message.empty() ? "" : " (" + v.message + ")") << std::endl;
    });
    if (!outcomes) {
      std::cerr << "workzone: " << outcomes.error().message << "\n";
      set_exit_code(2);
    }
    // A failed video is its entry's outcome (failed/<id>.json), not the task's.
  });
}

void add_merge(CLI::App& fleet, CLI::App* root) {
  auto dir_arg = std::make_shared<std::string>();
  auto* cmd =
      fleet.add_subcommand("merge", "Write batch_summary.json, the eval and the feed from the runs so far");
  cmd->add_option("dir", *dir_arg, "Fleet folder")->required();
  cmd->callback([dir_arg, root] {
    const FleetDir dir = fleet_dir(*dir_arg);
    MergeOptions options;
    options.feed = wzdx_feed_builder(root);
    auto merged = merge_fleet(dir, options);
    if (!merged) {
      std::cerr << "workzone: " << merged.error().message << "\n";
      set_exit_code(2);
      return;
    }
    print_merge(*merged, dir);
    set_exit_code(merge_exit_code(*merged));
  });
}

}  // namespace

void add_fleet_command(CLI::App& app) {
  auto* fleet =
      app.add_subcommand("fleet", "Process an archive of drives on a Slurm cluster (or here) and merge it");
  fleet->require_subcommand(1);
  add_plan(*fleet);
  add_submit(*fleet, &app);
  add_status(*fleet);
  add_task(*fleet);
  add_merge(*fleet, &app);
}

}  // namespace workzone::cli
