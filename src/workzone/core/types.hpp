#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace workzone {

/// One decoded frame. `index` is the true index in the source even when frames are skipped by a stride.
struct Frame {
  std::int64_t index = 0;
  double time_sec = 0.0;
  cv::Mat image;  // BGR, 8-bit, native resolution
};

/// One detected object, in native-resolution pixel coordinates.
struct Detection {
  std::string class_name;  // ROADWork class name, e.g. "Cone"
  float score = 0.0F;      // in [0, 1]
  cv::Rect2f box;          // x, y, width, height
  // Not seen in this frame: a device the detector tracks, reported at its last box for a frame or two.
  bool coasted = false;
};

/// Everything the temporal stages need about one processed frame; also the replay (JSONL) record.
struct FramePerception {
  std::int64_t frame = 0;
  double time_sec = 0.0;
  std::vector<Detection> detections;
  std::optional<double> clip;  // scene-verification score in [0, 1], when a verifier ran
};

enum class ZoneState { kOutside = 0, kApproaching = 1, kInside = 2, kExiting = 3 };

const char* to_string(ZoneState state);

/// Intersection over union of two boxes; 0 when their union is empty.
double box_iou(const cv::Rect2f& a, const cv::Rect2f& b);
std::optional<ZoneState> parse_zone_state(const std::string& text);

}  // namespace workzone
