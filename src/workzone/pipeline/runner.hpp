#pragma once
// The per-frame loop: source -> detector (or replayed perception) -> scene context, verifier, temporal core,
// speed stage -> one FrameResult per frame, handed to the sinks (output/frame_sink.hpp).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "workzone/config/config.hpp"
#include "workzone/core/result.hpp"
#include "workzone/output/frame_sink.hpp"
#include "workzone/output/run_summary.hpp"

namespace workzone {

struct RunOptions {
  std::string input;  // video, image folder, camera or GStreamer pipeline; may be empty with replay
  std::string replay_perception;  // JSONL trace to replay instead of running the detector
  std::string save_perception;    // where to write the perception trace ("" = out_dir/perception.jsonl)
  std::string out_dir;
  int stride = 1;                          // process every k-th frame (replay: records whose frame % k == 0)
  double folder_fps = 30.0;                // timestamps for image folders
  bool overlay = false;                    // write overlay.mp4
  std::optional<std::int64_t> max_frames;  // stop after this many processed frames
  // Speed reading: "auto" = a worker thread for live sources, deterministic inline reading otherwise;
  // "sync" / "async" force one (tests; benchmarking the live path on a file); "emulate" reads inline with the
  // live timing (SpeedReaderMode::kEmulated: the live path measured reproducibly); "off" disables it.
  std::string speed_mode = "auto";
  // Outputs beyond the run's files (live publishers): each run calls every factory once and gets the
  // frames after the file sinks and before summary.json is written.
  std::vector<std::function<Result<std::unique_ptr<FrameSink>>()>> extra_sinks;
};

struct RunProgress {
  std::int64_t frames_done = 0;
  std::int64_t frames_total = -1;  // -1 when unknown (live sources)
};

using ProgressCallback = std::function<void(const RunProgress&)>;

/// Runs the pipeline, writing timeline.csv, events.jsonl, perception.jsonl, summary.json and optionally
/// overlay.mp4 into out_dir as it goes (flushed per frame/event). On an error mid-run, everything written so
/// far is kept, summary.json records the error, and the error is returned.
Result<RunSummary> run_pipeline(const Config& config, const RunOptions& options,
                                const ProgressCallback& progress = {});

}  // namespace workzone
