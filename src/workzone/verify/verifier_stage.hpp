#pragma once
// When the verifier runs: only when c_yolo > fusion.clip_gate (the same gate under which the temporal core
// fuses c_clip at all) and at most every k-th processed frame, reusing the last score in between. The
// pipeline passes the temporal core's own c_yolo (TemporalCore::c_yolo), so the gate cannot disagree with it.
#include <cstdint>
#include <memory>
#include <optional>

#include "workzone/temporal/cue_score.hpp"
#include "workzone/verify/scene_verifier.hpp"

namespace workzone {

class VerifierStage {
 public:
  /// `scorer` must score like the temporal core's (same cue groups and cue scoring; e.g. a copy of
  /// TemporalCore::scorer()), so that c_yolo here is the core's c_yolo.
  VerifierStage(std::unique_ptr<SceneVerifier> verifier, CueScorer scorer, int every_n_frames);
  /// Without a scorer: only step(frame, detections, c_yolo, clip_gate) can be used.
  VerifierStage(std::unique_ptr<SceneVerifier> verifier, int every_n_frames);

  /// c_clip for the next processed frame:
  /// - std::nullopt when c_yolo <= clip_gate (the fusion ignores c_clip there; the verifier is not called);
  /// - a fresh verifier score when no call was made in the last every_n_frames - 1 processed frames;
  /// - otherwise the last score.
  /// So with every frame above the gate and k = 3 the verifier runs on frames 0, 3, 6, ...; when the gate
  /// opens later it runs at once rather than waiting for a multiple of k.
  Result<std::optional<double>> step(const cv::Mat& frame_bgr, const std::vector<Detection>& detections,
                                     double clip_gate);
  /// The same with the frame's c_yolo given (the temporal core's).
  Result<std::optional<double>> step(const cv::Mat& frame_bgr, const std::vector<Detection>& detections,
                                     double c_yolo, double clip_gate);

  std::int64_t calls() const { return calls_; }
  const SceneVerifier& verifier() const { return *verifier_; }

 private:
  std::unique_ptr<SceneVerifier> verifier_;
  std::optional<CueScorer> scorer_;
  int every_;
  std::int64_t frame_ = 0;  // processed frames seen so far
  std::optional<std::int64_t> last_call_frame_;
  double last_score_ = 0.0;
  std::int64_t calls_ = 0;
};

}  // namespace workzone
