#include "workzone/core/types.hpp"

#include <algorithm>
#include <cctype>

namespace workzone {

double box_iou(const cv::Rect2f& a, const cv::Rect2f& b) {
  const double inter = (a & b).area();
  const double uni = static_cast<double>(a.area()) + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

const char* to_string(ZoneState state) {
  switch (state) {
    case ZoneState::kOutside:
      return "OUTSIDE";
    case ZoneState::kApproaching:
      return "APPROACHING";
    case ZoneState::kInside:
      return "INSIDE";
    case ZoneState::kExiting:
      return "EXITING";
  }
  return "OUTSIDE";
}

std::optional<ZoneState> parse_zone_state(const std::string& text) {
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  // Same aliases as the reference metrics harness (out/approach/in/exit).
  if (lower == "outside" || lower == "out") return ZoneState::kOutside;
  if (lower == "approaching" || lower == "approach") return ZoneState::kApproaching;
  if (lower == "inside" || lower == "in") return ZoneState::kInside;
  if (lower == "exiting" || lower == "exit") return ZoneState::kExiting;
  return std::nullopt;
}

}  // namespace workzone
