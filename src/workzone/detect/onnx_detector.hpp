#pragma once
#include <memory>

#include "workzone/core/result.hpp"
#include "workzone/detect/detector.hpp"
#include "workzone/detect/detector_config.hpp"

namespace workzone {

/// An Ultralytics-compatible YOLO detector on ONNX Runtime (CPU). Refuses a model whose input is not
/// [1, 3, H, W] or whose output does not match the class-names file, naming both numbers.
Result<std::unique_ptr<Detector>> make_onnx_detector(const DetectorConfig& config);

}  // namespace workzone
