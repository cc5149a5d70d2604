#pragma once
// Model-independent parts of the Ultralytics-compatible detector: letterbox geometry, decoding of the two
// output layouts, and class-wise NMS. Kept free of ONNX Runtime so they are unit-tested directly.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/core/result.hpp"
#include "workzone/core/types.hpp"

namespace workzone {

struct Letterbox {
  double scale = 1.0;  // model pixels per native pixel
  double pad_x = 0.0;  // left padding in model pixels
  double pad_y = 0.0;  // top padding in model pixels
  /// Maps a box from model (letterboxed) coordinates back to native-frame coordinates, clipped to the frame.
  cv::Rect2f to_native(const cv::Rect2f& model_box, const cv::Size& native) const;
};

/// Resizes keeping aspect ratio and pads with grey 114 (Ultralytics' value) to `target` (w x h).
Letterbox letterbox(const cv::Mat& bgr, const cv::Size& target, cv::Mat& out);

enum class YoloLayout {
  kChannelsFirst,  // [1, 4+nc, N]: YOLOv8/11/12, rows cx, cy, w, h, class scores
  kAnchorsFirst,   // [1, N, 5+nc]: YOLOv5, columns cx, cy, w, h, objectness, class scores
};

/// Chooses the layout from the output shape and the number of class names; the error gives both numbers.
Result<YoloLayout> resolve_layout(const std::vector<std::int64_t>& output_shape, std::size_t num_classes);

struct YoloDecodeOptions {
  float confidence_threshold = 0.25F;
  float iou_threshold = 0.7F;
};

/// Decodes raw output into detections in model coordinates, then applies class-wise NMS.
std::vector<Detection> decode_yolo(const float* data, const std::vector<std::int64_t>& shape,
                                   YoloLayout layout, const std::vector<std::string>& class_names,
                                   const YoloDecodeOptions& options);

/// Greedy NMS per class (boxes of different classes never suppress each other); keeps the highest scores.
std::vector<Detection> class_wise_nms(std::vector<Detection> detections, float iou_threshold);

}  // namespace workzone
