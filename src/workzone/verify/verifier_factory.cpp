#include "workzone/verify/verifier_factory.hpp"

#include "workzone/verify/clip_verifier.hpp"
#include "workzone/verify/context_verifier.hpp"

namespace workzone {

std::string resolve_verifier(const Config& config, bool replaying_perception) {
  if (config.verifier.type != kVerifierAuto) return config.verifier.type;
  if (replaying_perception) return kVerifierNone;
  // The same test as resolve_preset(): the cue detector runs for kind "cue" and for "auto" without a model.
  const DetectorConfig& d = config.detector;
  const bool cue_runs = d.kind == "cue" || (d.kind == "auto" && d.model.empty());
  return cue_runs ? kVerifierContext : kVerifierNone;
}

namespace {
bool cue_detector_runs(const Config& config) {
  const DetectorConfig& d = config.detector;
  return d.kind == "cue" || (d.kind == "auto" && d.model.empty());
}
}  // namespace

std::string resolve_crop_verifier(const Config& config, bool replaying_perception) {
  if (config.crop_verifier.type != kCropVerifierAuto) return config.crop_verifier.type;
  return !replaying_perception && cue_detector_runs(config) ? kCropVerifierOnnx : kCropVerifierNone;
}

Result<std::unique_ptr<CropVerifier>> make_crop_verifier(const Config& config,
                                                         std::shared_ptr<InferenceRuntime> runtime,
                                                         bool replaying_perception) {
  if (resolve_crop_verifier(config, replaying_perception) == kCropVerifierNone)
    return std::unique_ptr<CropVerifier>();
  if (!runtime) return fail("crop_verifier needs ONNX Runtime, which could not be started");
  return CropVerifier::create(std::move(runtime), config.crop_verifier);
}

Result<std::unique_ptr<SceneVerifier>> make_verifier(const Config& config,
                                                     std::shared_ptr<InferenceRuntime> runtime,
                                                     bool replaying_perception) {
  const VerifierConfig& v = config.verifier;
  const std::string type = resolve_verifier(config, replaying_perception);
  if (type == kVerifierNone) return std::unique_ptr<SceneVerifier>();
  if (type == kVerifierContext)
    return std::unique_ptr<SceneVerifier>(std::make_unique<ContextVerifier>(v.context, config.cue_detector));
  if (type == kVerifierClip) {
    if (!runtime) return fail("verifier.type clip needs ONNX Runtime, which could not be started");
    auto clip = ClipVerifier::create(std::move(runtime), v.clip);
    if (!clip) return tl::unexpected(clip.error());
    return std::unique_ptr<SceneVerifier>(std::move(*clip));
  }
  return fail("verifier.type '" + type + "' is not implemented");
}

}  // namespace workzone
