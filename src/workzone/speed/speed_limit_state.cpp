#include "workzone/speed/speed_limit_state.hpp"

namespace workzone {

void SpeedLimitTracker::set(std::int64_t frame, const char* field, std::optional<int>& slot,
                            std::optional<int> value, const std::string& reason,
                            std::vector<SpeedEvent>& events) {
  if (slot == value) return;
  events.push_back({frame, field, slot, value, reason});
  slot = value;
}

std::vector<SpeedEvent> SpeedLimitTracker::update(std::int64_t frame,
                                                  const std::vector<SignDecision>& decisions,
                                                  ZoneState zone) {
  std::vector<SpeedEvent> events;
  for (const auto& d : decisions) {
    if (!plausible_limit(d.value_mph)) continue;
    const std::string why = "track " + std::to_string(d.track_id) + ": " + d.reason;
    switch (d.cls) {
      case ReadingClass::kRegulatory:
        set(frame, "speed_limit_mph", state_.speed_limit_mph, d.value_mph, why, events);
        state_.source = d.source;
        state_.confidence = d.confidence;
        state_.frame_confirmed = d.frame;
        // The announced limit is now in force (or superseded by what the sign says).
        set(frame, "pending_limit_mph", state_.pending_limit_mph, std::nullopt, "limit confirmed", events);
        break;
      case ReadingClass::kPending:
        set(frame, "pending_limit_mph", state_.pending_limit_mph, d.value_mph, why, events);
        break;
      case ReadingClass::kAdvisory:
        set(frame, "advisory_mph", state_.advisory_mph, d.value_mph, why, events);
        break;
      case ReadingClass::kConditional:
        if (state_.conditional != d.condition) state_.conditional = d.condition;
        set(frame, "conditional", state_.conditional_limit_mph, d.value_mph, why + " (" + d.condition + ")",
            events);
        break;
      default:
        break;
    }
  }
  // G20-2 ends the zone but does not restore a limit by itself, so leaving the zone clears everything
  // rather than inventing the previous value.
  if (zone == ZoneState::kOutside && zone_ != ZoneState::kOutside) {
    const std::string why = std::string("zone ended (") + to_string(zone_) + " -> OUTSIDE)";
    set(frame, "speed_limit_mph", state_.speed_limit_mph, std::nullopt, why, events);
    set(frame, "pending_limit_mph", state_.pending_limit_mph, std::nullopt, why, events);
    set(frame, "advisory_mph", state_.advisory_mph, std::nullopt, why, events);
    set(frame, "conditional", state_.conditional_limit_mph, std::nullopt, why, events);
    state_ = SpeedLimitState{};
  }
  zone_ = zone;
  return events;
}

}  // namespace workzone
