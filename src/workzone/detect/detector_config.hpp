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
  v.choice(
      "kind", c.kind, {"auto", "cue", "onnx"},
      "Which detector runs: auto = the ONNX model when `model` is set, else the training-free cue detector");
  v.text("model", c.model, "Path to an Ultralytics-compatible YOLO .onnx (YOLOv5/v8/11/12 output layouts)");
  v.text(
      "names", c.names,
      "Ultralytics-style YAML of the model's class names; empty = the 48 ROADWork classes in training order");
  v.number("confidence_threshold", c.confidence_threshold, 0.0, 1.0,
           "ONNX detector: detections below this score are dropped");
  v.number("iou_threshold", c.iou_threshold, 0.0, 1.0, "ONNX detector: class-wise NMS overlap");
  v.integer("input_size", c.input_size, 32, 4096,
            "ONNX detector: letterbox side in pixels; must match the export");
  v.integer("threads", c.threads, 1, 64, "ONNX detector: ONNX Runtime intra-op threads");
}

}  // namespace workzone
