#pragma once
#include <memory>

#include "workzone/config/config.hpp"
#include "workzone/core/inference_runtime.hpp"
#include "workzone/verify/scene_verifier.hpp"

namespace workzone {

/// The verifier `verifier.type` asks for: nullptr for "none" (c_clip stays empty), a ClipVerifier for
/// "clip" (needs `runtime`). New verifier types are added here and to the choice in verifier_config.hpp.
Result<std::unique_ptr<SceneVerifier>> make_verifier(const Config& config,
                                                     std::shared_ptr<InferenceRuntime> runtime);

}  // namespace workzone
