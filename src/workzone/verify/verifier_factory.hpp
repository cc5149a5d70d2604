#pragma once
#include <memory>

#include "workzone/config/config.hpp"
#include "workzone/core/inference_runtime.hpp"
#include "workzone/verify/crop_verifier.hpp"
#include "workzone/verify/scene_verifier.hpp"

namespace workzone {

/// What `verifier.type` resolves to: "none", "clip" or "context" ("auto" -> "context" when the cue
/// detector runs and no perception is replayed, else "none").
std::string resolve_verifier(const Config& config, bool replaying_perception = false);

/// The verifier the resolved type asks for: nullptr for "none" (c_clip stays empty), a ClipVerifier for
/// "clip" (needs `runtime`; `runtime` may be null for the others), a ContextVerifier for "context". New
/// verifier types are added here and to the choice in verifier_config.hpp.
Result<std::unique_ptr<SceneVerifier>> make_verifier(const Config& config,
                                                     std::shared_ptr<InferenceRuntime> runtime,
                                                     bool replaying_perception = false);

/// What `crop_verifier.type` resolves to: "none" or "onnx" ("auto" -> "onnx" when the cue detector runs and
/// no perception is replayed).
std::string resolve_crop_verifier(const Config& config, bool replaying_perception = false);

/// The crop verifier the resolved type asks for, or nullptr for "none".
Result<std::unique_ptr<CropVerifier>> make_crop_verifier(const Config& config,
                                                         std::shared_ptr<InferenceRuntime> runtime,
                                                         bool replaying_perception = false);

}  // namespace workzone
