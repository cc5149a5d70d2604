#pragma once
// The per-frame loop: source -> detector (or replayed perception) -> temporal core -> outputs.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "workzone/config/config.hpp"
#include "workzone/core/result.hpp"
#include "workzone/speed/speed_reader.hpp"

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
};

struct RunSummary {
  std::string input_description;
  std::string detector;  // which detector ran ("replay:<file>" when replaying)
  std::string verifier = "none";
  std::string preset;       // temporal preset in force ("paper" or "cue")
  std::int64_t frames = 0;  // processed frames
  double seconds_wall = 0.0;
  double seconds_media = 0.0;                // first to last processed frame time
  std::array<double, 4> seconds_in_state{};  // by ZoneState, media time
  int transitions = 0;
  bool speed_reading = false;       // OCR ran on this input
  std::string speed_mode;           // "sync (every 5th frame)" / "async (3 Hz)"
  std::string speed_warning;        // why speed reading is off (models missing, no pixels, ...)
  int speed_limits_confirmed = 0;   // regulatory limit changes to a value (not clears)
  std::int64_t speed_readings = 0;  // OCR readings produced
  SpeedReaderStats speed_ocr;       // how much OCR ran (a live source reads what the worker keeps up with)

  // Scene verification and scene context. `verifier` above names the SceneVerifier ("none", "clip", ...).
  std::int64_t verifier_calls = 0;     // frames the verifier actually ran on (gate and cadence)
  std::string scene_context = "none";  // scene-context classifier ("none" or "onnx:<file>")
  int scene_context_changes = 0;       // smoothed-label changes (each switched the temporal preset)
  double fps() const { return seconds_wall > 0 ? static_cast<double>(frames) / seconds_wall : 0.0; }
  std::string one_line() const;
};

struct RunProgress {
  std::int64_t frames_done = 0;
  std::int64_t frames_total = -1;  // -1 when unknown (live sources)
};

using ProgressCallback = std::function<void(const RunProgress&)>;

/// Runs the pipeline, writing timeline.csv, events.jsonl, perception.jsonl, summary.json and optionally
/// overlay.mp4 into out_dir as it goes (flushed per frame/event). On an error mid-run, everything written so
/// far is kept and the error is returned.
Result<RunSummary> run_pipeline(const Config& config, const RunOptions& options,
                                const ProgressCallback& progress = {});

}  // namespace workzone
