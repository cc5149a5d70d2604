#pragma once
// Runs the scene classifier every k-th processed frame, smooths its labels with a short majority vote and,
// when the smoothed label changes, returns that context's temporal parameters for the caller to apply.
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "workzone/context/scene_classifier.hpp"
#include "workzone/temporal/temporal_core.hpp"

namespace workzone {

/// Majority vote over the last `window` labels. A tie keeps the current label when it is among the tied
/// ones, otherwise the tied label seen most recently wins.
class ContextVote {
 public:
  explicit ContextVote(int window) : window_(std::max(1, window)) {}
  /// Adds one classification and returns the smoothed label.
  const std::string& add(const std::string& label);
  const std::string& current() const { return current_; }  // "" before the first vote

 private:
  std::size_t window_;
  std::deque<std::string> votes_;
  std::string current_;
};

/// The temporal parameters a context switch puts in force (TemporalCore::set_parameters).
struct TemporalParameterChange {
  FusionConfig fusion;
  StateMachineConfig state_machine;
};

struct SceneContextStep {
  std::optional<SceneClassification> classification;  // set on frames where the classifier ran
  bool changed = false;                               // the smoothed label changed on this frame
  std::string label;                                  // smoothed label ("" before the first classification)
  std::optional<TemporalParameterChange> parameters;  // set when `changed`: what the core runs with now
};

class SceneContextStage {
 public:
  /// `base` is the configured temporal parameters (what holds before the first classification and for a
  /// context without a preset).
  SceneContextStage(std::unique_ptr<SceneClassifier> classifier, SceneContextConfig config,
                    TemporalConfig base);

  /// Call once per processed frame before the temporal core's step; the caller applies `parameters`.
  Result<SceneContextStep> step(const cv::Mat& frame_bgr);
  /// step(frame_bgr), then applies the parameter change to `core`.
  Result<SceneContextStep> step(const cv::Mat& frame_bgr, TemporalCore& core);

  const std::string& label() const { return vote_.current(); }
  const SceneClassifier& classifier() const { return *classifier_; }
  std::int64_t classifications() const { return classifications_; }
  int changes() const { return changes_; }
  /// The parameters the core runs with in `label` (base for "" or a context without a preset).
  TemporalConfig parameters_for(const std::string& label) const;

 private:
  std::unique_ptr<SceneClassifier> classifier_;
  SceneContextConfig config_;
  TemporalConfig base_;
  ContextVote vote_;
  std::int64_t frame_ = 0;
  std::int64_t classifications_ = 0;
  int changes_ = 0;
};

}  // namespace workzone
