#pragma once
#include <optional>
#include <string>

#include "workzone/core/types.hpp"
#include "workzone/temporal/temporal_config.hpp"

namespace workzone {

struct StateTransition {
  ZoneState from = ZoneState::kOutside;
  ZoneState to = ZoneState::kOutside;
  const char* reason = "";  // which rule fired, e.g. "score >= entry_threshold"
};

/// The four-state work-zone machine on the smoothed score. At most one transition per step; durations use
/// frame timestamps, so a config behaves the same at any fps or stride.
class ZoneStateMachine {
 public:
  explicit ZoneStateMachine(StateMachineConfig config) : config_(config) {}

  /// Advances by one processed frame with smoothed score `s` at `time_sec` (non-decreasing).
  std::optional<StateTransition> step(double s, double time_sec);

  ZoneState state() const { return state_; }
  const StateMachineConfig& config() const { return config_; }
  /// New thresholds and durations from the next step on; the state, its entry time and the running
  /// below-approach timer are kept (used when the scene context changes mid-drive).
  void set_config(const StateMachineConfig& config) { config_ = config; }
  /// Time at which the current state was entered (the first step's time for the initial OUTSIDE).
  double state_entered_sec() const { return entered_sec_; }

 private:
  bool below_held(double time_sec) const;
  void enter(ZoneState next, double time_sec);

  StateMachineConfig config_;
  ZoneState state_ = ZoneState::kOutside;
  double entered_sec_ = 0.0;
  bool started_ = false;
  std::optional<double> below_since_;  // start of the current run of s < approach_threshold in this state
  bool reentry_disarmed_ = false;      // set by an APPROACHING timeout, cleared once s drops below approach
};

}  // namespace workzone
