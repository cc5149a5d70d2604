#pragma once
// The pipeline's typed result of one processed frame, and the interface of everything that consumes it:
// the files of a run (timeline.csv, events.jsonl, ...) and live publishers alike. See docs/architecture.md.
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "workzone/core/result.hpp"
#include "workzone/core/types.hpp"
#include "workzone/output/run_summary.hpp"
#include "workzone/speed/speed_stage.hpp"
#include "workzone/temporal/temporal_core.hpp"

namespace workzone {

/// The scene-context label changed on this frame (and with it the temporal parameters).
struct SceneContextChange {
  std::string label;         // the new smoothed label
  double probability = 0.0;  // the classifier's probability on this frame
};

/// Everything the pipeline knows about one processed frame.
struct FrameResult {
  FramePerception perception;  // detections as scored, with the verifier's c_clip when one ran
  TemporalOutput temporal;     // scores, state and transition after this frame
  SpeedStepOutput speed;       // speed columns, events and OCR readings (empty when speed reading is off)
  std::optional<SceneContextChange> scene_context;
  cv::Mat image;  // the frame at native resolution; empty when a trace is replayed without its video
  // A position source (GPS) adds its fix here.
};

/// One output of a run. The runner calls write() once per processed frame, in order, then write_late()
/// once when the speed stage had readings after the last frame, then finish() once at the end, whether the
/// run completed or not (summary.error says why not). A sink that returns an error stops the run; the
/// other sinks are still finished, and summary.json records the error.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual Status write(const FrameResult& frame) = 0;
  /// Speed events and readings that arrived after the last frame (the async OCR worker's last results).
  virtual Status write_late(const SpeedStepOutput& late) {
    (void)late;
    return {};
  }
  /// Closes the output (a video writer writes its index); `summary` is final except for later sinks'
  /// finish errors.
  virtual Status finish(const RunSummary& summary) {
    (void)summary;
    return {};
  }
};

}  // namespace workzone
