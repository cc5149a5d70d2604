#include "workzone/detect/detector_factory.hpp"

#include "workzone/detect/cue_detector.hpp"
#include "workzone/detect/onnx_detector.hpp"

namespace workzone {

Result<std::unique_ptr<Detector>> make_detector(const Config& config) {
  const DetectorConfig& d = config.detector;
  if (d.kind == "onnx" || (d.kind == "auto" && !d.model.empty())) return make_onnx_detector(d);
  auto cue = CueDetector::create(config.cue_detector);
  if (!cue) return tl::unexpected(cue.error());
  return std::unique_ptr<Detector>(std::move(*cue));
}

}  // namespace workzone
