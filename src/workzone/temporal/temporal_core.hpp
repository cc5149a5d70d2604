#pragma once
#include <optional>

#include "workzone/core/types.hpp"
#include "workzone/temporal/cue_score.hpp"
#include "workzone/temporal/fusion.hpp"
#include "workzone/temporal/state_machine.hpp"

namespace workzone {

struct TemporalConfig {
  FusionConfig fusion;
  StateMachineConfig state_machine;
  CueGroupsConfig cue_groups;
  CueScoringConfig cue_scoring;
};

struct TemporalOutput {
  std::int64_t frame = 0;
  double time_sec = 0.0;
  double c_yolo = 0.0;
  std::optional<double> c_clip;
  double c_fused = 0.0;
  double c_ema = 0.0;
  ZoneState state = ZoneState::kOutside;
  std::optional<StateTransition> transition;
};

/// Cue scoring, verification fusion, EMA and the state machine, one processed frame at a time.
/// Holds per-drive state; not shared between threads.
class TemporalCore {
 public:
  explicit TemporalCore(const TemporalConfig& config)
      : fusion_(config.fusion),
        scorer_(config.cue_groups, config.cue_scoring),
        ema_(config.fusion.ema_beta),
        machine_(config.state_machine) {}

  TemporalOutput step(const FramePerception& perception) {
    TemporalOutput out;
    out.frame = perception.frame;
    out.time_sec = perception.time_sec;
    out.c_yolo = c_yolo(perception);
    out.c_clip = perception.clip;
    out.c_fused = fuse_scores(out.c_yolo, perception.clip, fusion_);
    out.c_ema = ema_.update(out.c_fused);
    out.transition = machine_.step(out.c_ema, perception.time_sec);
    out.state = machine_.state();
    return out;
  }

  /// The c_yolo step() computes for `perception` (the verifier's gate is this value).
  double c_yolo(const FramePerception& perception) const { return scorer_.score(perception.detections); }

  const CueScorer& scorer() const { return scorer_; }
  const FusionConfig& fusion() const { return fusion_; }
  const StateMachineConfig& state_machine() const { return machine_.config(); }

  /// Swaps the fusion weights/gate, EMA beta and state-machine thresholds from the next frame on without
  /// resetting the EMA value or the state (scene-context presets). Cue groups stay as constructed.
  void set_parameters(const FusionConfig& fusion, const StateMachineConfig& state_machine) {
    fusion_ = fusion;
    ema_.set_beta(fusion.ema_beta);
    machine_.set_config(state_machine);
  }

 private:
  FusionConfig fusion_;
  CueScorer scorer_;
  Ema ema_;
  ZoneStateMachine machine_;
};

}  // namespace workzone
