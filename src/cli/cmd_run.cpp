#include <unistd.h>

#include <cstdio>
#include <iostream>

#include <filesystem>
#include "cli/commands.hpp"
#include "workzone/config/config.hpp"

#include "workzone/pipeline/batch.hpp"
#include "workzone/pipeline/runner.hpp"

namespace workzone::cli {
namespace {

struct RunArgs {
  RunOptions options;
  std::string config_path;
  bool quiet = false;
  int jobs = 2;
};

void print_progress(const RunProgress& p) {
  if (p.frames_total > 0) {
    const double frac =
        std::min(1.0, static_cast<double>(p.frames_done) / static_cast<double>(p.frames_total));
    const int filled = static_cast<int>(frac * 40);
    std::fprintf(stderr, "\r[%-40s] %5.1f%% %lld/%lld frames",
                 std::string(static_cast<std::size_t>(filled), '#').c_str(), frac * 100.0,
                 static_cast<long long>(p.frames_done), static_cast<long long>(p.frames_total));
  } else {
    std::fprintf(stderr, "\r%lld frames", static_cast<long long>(p.frames_done));
  }
  std::fflush(stderr);
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  auto* cmd = app.add_subcommand(
      "run", "Run the work-zone pipeline on a video, image folder, camera or perception trace");
  cmd->add_option(
      "--input,-i", args->options.input,
      "Video file, image folder, camera (0 or /dev/videoN) or GStreamer pipeline ending in appsink");
  cmd->add_option("--replay-perception", args->options.replay_perception,
                  "Replay per-frame perception (JSONL) instead of running the detector");
  cmd->add_option("--save-perception", args->options.save_perception,
                  "Where to write the perception trace (default OUT/perception.jsonl)");
  cmd->add_option("--config,-c", args->config_path, "YAML config (see `workzone config` for every key)");
  cmd->add_option("--stride", args->options.stride, "Process every k-th frame")->check(CLI::PositiveNumber);
  cmd->add_option("--fps", args->options.folder_fps, "Frame rate of an image folder")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-frames", args->options.max_frames, "Stop after this many processed frames");
  cmd->add_flag("--overlay", args->options.overlay,
                "Write overlay.mp4 with boxes, state banner and confidence plot");
  cmd->add_option("--jobs,-j", args->jobs, "Videos processed at once when --input is a folder of videos")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--speed-mode", args->options.speed_mode,
                  "Speed reading: auto (async for live sources, sync for files), async (OCR worker at "
                  "speed.ocr_hz, never blocks the frame loop), sync (inline every speed.sync_every frames, "
                  "reproducible), emulate (inline with the live timing: passes at speed.ocr_hz, readings "
                  "late by speed.emulated_crop_ms a crop; the live path's numbers, reproducible) or off")
      ->check(CLI::IsMember({"auto", "async", "sync", "emulate", "off"}))
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", args->quiet, "No progress bar or summary line");
  cmd->add_option("--out,-o", args->options.out_dir, "Output directory")->required();
  cmd->callback([args] {
    Result<Config> config =
        args->config_path.empty() ? Result<Config>(Config{}) : load_config(args->config_path);
    if (!config) {
      std::cerr << "workzone: " << config.error().message << "\n";
      set_exit_code(2);
      return;
    }
    const bool show_progress = !args->quiet && isatty(STDERR_FILENO);
    std::error_code ec;
    if (std::filesystem::is_directory(args->options.input, ec) && !list_videos(args->options.input).empty()) {
      BatchOptions batch{args->options, args->jobs};
      auto result =
          run_batch(*config, args->options.input, batch, [&](int done, int total, const std::string& video) {
            if (!args->quiet) std::fprintf(stderr, "[%d/%d] %s\n", done, total, video.c_str());
          });
      if (!result) {
        std::cerr << "workzone: " << result.error().message << "\n";
        set_exit_code(2);
        return;
      }
      for (const auto& [video, error] : result->failed) std::cerr << "workzone: failed: " << error << "\n";
      if (!args->quiet)
        std::cout << "batch: " << result->done << " processed, " << result->skipped << " already done, "
                  << result->failed.size() << " failed -> " << args->options.out_dir
                  << "/batch_summary.json\n";
      set_exit_code(result->failed.empty() ? 0 : 1);
      return;
    }
    auto summary = run_pipeline(*config, args->options,
                                show_progress ? ProgressCallback(print_progress) : ProgressCallback());
    if (show_progress) std::fprintf(stderr, "\n");
    if (!summary) {
      std::cerr << "workzone: " << summary.error().message << "\n";
      std::cerr << "workzone: outputs written so far are kept in " << args->options.out_dir << "\n";
      set_exit_code(1);
      return;
    }
    if (!args->quiet) std::cout << summary->one_line() << "\n";
  });
}

}  // namespace workzone::cli
