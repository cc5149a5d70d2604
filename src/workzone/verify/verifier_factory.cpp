#include "workzone/verify/verifier_factory.hpp"

#include "workzone/verify/clip_verifier.hpp"

namespace workzone {

Result<std::unique_ptr<SceneVerifier>> make_verifier(const Config& config,
                                                     std::shared_ptr<InferenceRuntime> runtime) {
  const VerifierConfig& v = config.verifier;
  if (v.type == "none") return std::unique_ptr<SceneVerifier>();
  if (v.type == "clip") {
    if (!runtime) return fail("verifier.type clip needs ONNX Runtime, which could not be started");
    auto clip = ClipVerifier::create(std::move(runtime), v.clip);
    if (!clip) return tl::unexpected(clip.error());
    return std::unique_ptr<SceneVerifier>(std::move(*clip));
  }
  // Further verifier types (e.g. the model-free "context" verifier) return their implementation here.
  return fail("verifier.type '" + v.type + "' is not implemented");
}

}  // namespace workzone
