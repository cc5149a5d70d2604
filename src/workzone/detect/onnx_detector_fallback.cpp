// Without ONNX Runtime the ONNX detector is unavailable; say so instead of failing to link.
#ifndef WORKZONE_HAVE_ORT
#include "workzone/detect/onnx_detector.hpp"

namespace workzone {
Result<std::unique_ptr<Detector>> make_onnx_detector(const DetectorConfig& config) {
  return fail(config.model + ": this build has no ONNX Runtime (run scripts/setup.sh and rebuild)");
}
}  // namespace workzone
#endif
