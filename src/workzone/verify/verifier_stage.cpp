#include "workzone/verify/verifier_stage.hpp"

#include <algorithm>
#include <cmath>

namespace workzone {

VerifierStage::VerifierStage(std::unique_ptr<SceneVerifier> verifier, CueScorer scorer, int every_n_frames)
    : verifier_(std::move(verifier)), scorer_(std::move(scorer)), every_(std::max(1, every_n_frames)) {}

VerifierStage::VerifierStage(std::unique_ptr<SceneVerifier> verifier, int every_n_frames)
    : verifier_(std::move(verifier)), every_(std::max(1, every_n_frames)) {}

Result<std::optional<double>> VerifierStage::step(const cv::Mat& frame_bgr,
                                                  const std::vector<Detection>& detections,
                                                  double clip_gate) {
  if (!scorer_) return fail("verifier stage made without a cue scorer needs the frame's c_yolo");
  return step(frame_bgr, detections, scorer_->score(detections), clip_gate);
}

Result<std::optional<double>> VerifierStage::step(const cv::Mat& frame_bgr,
                                                  const std::vector<Detection>& detections, double c_yolo,
                                                  double clip_gate) {
  const std::int64_t frame = frame_++;
  if (c_yolo <= clip_gate) return std::optional<double>();
  if (last_call_frame_ && frame - *last_call_frame_ < every_) return std::optional<double>(last_score_);
  auto score = verifier_->verify(frame_bgr, detections);
  if (!score) return tl::unexpected(score.error());
  if (!std::isfinite(*score) || *score < 0.0 || *score > 1.0)
    return fail("verifier " + verifier_->name() + " returned " + std::to_string(*score) +
                ", not a score in [0, 1]");
  ++calls_;
  last_call_frame_ = frame;
  last_score_ = *score;
  return std::optional<double>(*score);
}

}  // namespace workzone
