#include "workzone/detect/detector_factory.hpp"

#include "workzone/detect/onnx_detector.hpp"

namespace workzone {

Result<std::unique_ptr<Detector>> make_detector(const Config& config) {
  const DetectorConfig& d = config.detector;
  if (d.kind == "onnx" || (d.kind == "auto" && !d.model.empty())) return make_onnx_detector(d);
  return fail(
      "no detector available: set detector.model to an ONNX model, or replay perception with "
      "--replay-perception");
}

}  // namespace workzone
