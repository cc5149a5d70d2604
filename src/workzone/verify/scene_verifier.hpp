#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/core/result.hpp"
#include "workzone/core/types.hpp"

namespace workzone {

class SceneVerifier {
 public:
  virtual ~SceneVerifier() = default;
  virtual std::string name() const = 0;  // "clip", "context", ...
  // Score in [0,1] that the frame shows an active work zone. frame_bgr is the native-resolution frame.
  virtual Result<double> verify(const cv::Mat& frame_bgr, const std::vector<Detection>& detections) = 0;
};

}  // namespace workzone
