#pragma once
#include <memory>

#include "workzone/config/config.hpp"
#include "workzone/detect/detector.hpp"

namespace workzone {

/// The detector the config asks for: "onnx" (detector.model), "cue" (built-in, training-free), or "auto"
/// (the ONNX model when one is set, otherwise the cue detector).
Result<std::unique_ptr<Detector>> make_detector(const Config& config);

}  // namespace workzone
