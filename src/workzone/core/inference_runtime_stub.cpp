// Without ONNX Runtime the runtime reports that it is unavailable instead of failing to link.
#ifndef WORKZONE_HAVE_ORT
#include "workzone/core/inference_runtime.hpp"

namespace workzone {

struct InferenceRuntime::Impl {};
InferenceRuntime::InferenceRuntime(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
InferenceRuntime::~InferenceRuntime() = default;
Result<std::shared_ptr<InferenceRuntime>> InferenceRuntime::create() {
  return fail("this build has no ONNX Runtime (run scripts/setup.sh and reconfigure)");
}

}  // namespace workzone
#endif
