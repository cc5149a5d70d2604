#pragma once
#include <string>

namespace workzone {

struct DetectorConfig {
  // "auto": the ONNX model when `model` is set, otherwise the built-in training-free cue detector.
  std::string kind = "auto";
  std::string model;  // path to an Ultralytics-compatible YOLO .onnx
  std::string names;  // YAML class-name file; empty = the 48 ROADWork classes in training order
  // Detections below this score are dropped. The paper's production value is 0.25 (0.43 on Jetson).
  double confidence_threshold = 0.25;
  // Class-wise NMS overlap. 0.7 is Ultralytics' default (the reference never passed its own value).
  double iou_threshold = 0.70;
  int input_size = 640;  // letterbox side in pixels; must match the export
  int threads = 1;       // ONNX Runtime intra-op threads; 1 leaves a core for decoding and OCR
};

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, DetectorConfig> {
  v.choice("kind", c.kind, {"auto", "cue", "onnx"});
  v.text("model", c.model);
  v.text("names", c.names);
  v.number("confidence_threshold", c.confidence_threshold, 0.0, 1.0);
  v.number("iou_threshold", c.iou_threshold, 0.0, 1.0);
  v.integer("input_size", c.input_size, 32, 4096);
  v.integer("threads", c.threads, 1, 64);
}

}  // namespace workzone
