#pragma once
// The law-aware speed output: a confirmed legal limit plus separate pending, advisory and conditional
// values. A confirmed limit holds until another is confirmed or the zone ends; every change is an event.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "workzone/core/types.hpp"
#include "workzone/speed/sign_tracker.hpp"

namespace workzone {

struct SpeedLimitState {
  std::optional<int> speed_limit_mph;
  LimitSource source = LimitSource::kStaticSign;
  double confidence = 0.0;
  std::int64_t frame_confirmed = -1;
  std::optional<int> pending_limit_mph;
  std::optional<int> advisory_mph;
  std::optional<int> conditional_limit_mph;
  std::string conditional;  // e.g. "workers_present"; empty when no conditional limit
};

struct SpeedEvent {
  std::int64_t frame = 0;
  std::string field;  // "speed_limit_mph", "pending_limit_mph", "advisory_mph", "conditional"
  std::optional<int> from;
  std::optional<int> to;
  std::string reason;
};

class SpeedLimitTracker {
 public:
  /// Applies the decisions confirmed in this frame, then the zone state; returns the changes.
  std::vector<SpeedEvent> update(std::int64_t frame, const std::vector<SignDecision>& decisions,
                                 ZoneState zone);
  const SpeedLimitState& state() const { return state_; }

 private:
  void set(std::int64_t frame, const char* field, std::optional<int>& slot, std::optional<int> value,
           const std::string& reason, std::vector<SpeedEvent>& events);
  SpeedLimitState state_;
  ZoneState zone_ = ZoneState::kOutside;
};

}  // namespace workzone
