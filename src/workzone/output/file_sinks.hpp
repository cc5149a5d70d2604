#pragma once
// The files of a run, each a FrameSink: timeline.csv, events.jsonl, perception.jsonl, thumbnails/,
// speed_readings.jsonl, overlay.mp4 and summary.json.
#include <memory>
#include <optional>
#include <string>

#include "workzone/detect/perception_io.hpp"
#include "workzone/output/event_writer.hpp"
#include "workzone/output/frame_sink.hpp"
#include "workzone/output/overlay.hpp"
#include "workzone/output/timeline_writer.hpp"

namespace workzone {

/// timeline.csv: one row per frame.
class TimelineSink : public FrameSink {
 public:
  static Result<std::unique_ptr<TimelineSink>> create(const std::string& path);
  Status write(const FrameResult& frame) override;

 private:
  explicit TimelineSink(TimelineWriter writer) : writer_(std::move(writer)) {}
  TimelineWriter writer_;
};

/// events.jsonl: scene-context changes, state transitions and the speed stage's events, in that order per
/// frame.
class EventsSink : public FrameSink {
 public:
  static Result<std::unique_ptr<EventsSink>> create(const std::string& path);
  Status write(const FrameResult& frame) override;
  Status write_late(const SpeedStepOutput& late) override;

 private:
  explicit EventsSink(EventWriter writer) : writer_(std::move(writer)) {}
  EventWriter writer_;
};

/// perception.jsonl: the frame's perception (with c_clip), so a replay reproduces the run.
class PerceptionSink : public FrameSink {
 public:
  static Result<std::unique_ptr<PerceptionSink>> create(const std::string& path);
  Status write(const FrameResult& frame) override;

 private:
  explicit PerceptionSink(PerceptionWriter writer) : writer_(std::move(writer)) {}
  PerceptionWriter writer_;
};

/// thumbnails/<frame>_<FROM>-<TO>.jpg: a 320 px wide JPEG of each transition frame that has pixels.
class ThumbnailSink : public FrameSink {
 public:
  explicit ThumbnailSink(std::string dir) : dir_(std::move(dir)) {}
  Status write(const FrameResult& frame) override;

 private:
  std::string dir_;
};

/// speed_readings.jsonl: every OCR reading, for diagnosing misses.
class SpeedReadingsSink : public FrameSink {
 public:
  static Result<std::unique_ptr<SpeedReadingsSink>> create(const std::string& path);
  Status write(const FrameResult& frame) override;
  Status write_late(const SpeedStepOutput& late) override;

 private:
  SpeedReadingsSink(std::string path, std::unique_ptr<std::ofstream> out)
      : path_(std::move(path)), out_(std::move(out)) {}
  Status write_readings(const SpeedStepOutput& speed);
  std::string path_;
  std::unique_ptr<std::ofstream> out_;
};

/// overlay.mp4: each frame with pixels, drawn by OverlayRenderer. `scorer` must outlive the sink.
class OverlaySink : public FrameSink {
 public:
  OverlaySink(const std::string& path, double fps, const StateMachineConfig& thresholds,
              const CueScorer& scorer)
      : renderer_(OverlayConfig{}, thresholds, scorer), video_(std::in_place, path, fps) {}
  Status write(const FrameResult& frame) override;
  Status finish(const RunSummary& summary) override;

 private:
  OverlayRenderer renderer_;
  std::optional<OverlayVideoWriter> video_;
};

/// summary.json, written at finish.
class SummarySink : public FrameSink {
 public:
  explicit SummarySink(std::string path) : path_(std::move(path)) {}
  Status write(const FrameResult&) override { return {}; }
  Status finish(const RunSummary& summary) override;

 private:
  std::string path_;
};

}  // namespace workzone
