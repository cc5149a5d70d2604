#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/core/result.hpp"
#include "workzone/core/types.hpp"

namespace workzone {

/// A per-frame object detector. Implementations: OnnxDetector (Ultralytics-compatible YOLO on ONNX Runtime),
/// CueDetector (training-free, the default), and ReplayDetector-style sources of recorded perception.
class Detector {
 public:
  virtual ~Detector() = default;
  /// Detections in native-resolution pixel coordinates of `bgr`.
  virtual Result<std::vector<Detection>> detect(const cv::Mat& bgr) = 0;
  /// Short human-readable name for summaries, e.g. "onnx:model.onnx".
  virtual std::string name() const = 0;
};

}  // namespace workzone
