#include "workzone/temporal/state_machine.hpp"

namespace workzone {

// Frame times are sums and quotients of floats (e.g. 1.67 - 1.0 < 0.67 in binary), so durations get a
// tolerance far below any frame interval.
constexpr double kTimeEpsilon = 1e-9;

bool ZoneStateMachine::below_held(double time_sec) const {
  return below_since_ && time_sec - *below_since_ >= config_.outside_confirm_s - kTimeEpsilon;
}

void ZoneStateMachine::enter(ZoneState next, double time_sec) {
  state_ = next;
  entered_sec_ = time_sec;
}

std::optional<StateTransition> ZoneStateMachine::step(double s, double time_sec) {
  if (!started_) {
    started_ = true;
    entered_sec_ = time_sec;
  }
  const bool below = s < config_.approach_threshold;
  if (below) {
    if (!below_since_) below_since_ = time_sec;
  } else {
    below_since_.reset();
  }

  const ZoneState from = state_;
  const char* reason = nullptr;
  bool timed_out = false;
  switch (state_) {
    case ZoneState::kOutside:
      if (below) {
        reentry_disarmed_ = false;
      } else if (!reentry_disarmed_) {
        enter(ZoneState::kApproaching, time_sec);
        reason = "score >= approach_threshold";
      }
      break;
    case ZoneState::kApproaching:
      if (s >= config_.entry_threshold) {
        enter(ZoneState::kInside, time_sec);
        reason = "score >= entry_threshold";
      } else if (below_held(time_sec)) {
        enter(ZoneState::kOutside, time_sec);
        reason = "score < approach_threshold for outside_confirm_s";
      } else if (time_sec - entered_sec_ >= config_.approach_timeout_s - kTimeEpsilon) {
        enter(ZoneState::kOutside, time_sec);
        reason = "approach_timeout_s elapsed";
        timed_out = true;
      }
      break;
    case ZoneState::kInside:
      if (s < config_.exit_threshold) {
        enter(ZoneState::kExiting, time_sec);
        reason = "score < exit_threshold";
      }
      break;
    case ZoneState::kExiting:
      if (s >= config_.entry_threshold) {
        enter(ZoneState::kInside, time_sec);
        reason = "score >= entry_threshold";
      } else if (below_held(time_sec)) {
        enter(ZoneState::kOutside, time_sec);
        reason = "score < approach_threshold for outside_confirm_s";
      }
      break;
  }
  if (!reason) return std::nullopt;
  // A run of low evidence counts only from the frame its state was entered on.
  below_since_ = below ? std::optional<double>(time_sec) : std::nullopt;
  if (state_ == ZoneState::kOutside) reentry_disarmed_ = timed_out;
  return StateTransition{from, state_, reason};
}

}  // namespace workzone
