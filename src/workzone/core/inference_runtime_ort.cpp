#include "workzone/core/inference_runtime_ort.hpp"

namespace workzone {

InferenceRuntime::InferenceRuntime(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
InferenceRuntime::~InferenceRuntime() = default;

Result<std::shared_ptr<InferenceRuntime>> InferenceRuntime::create() {
  try {
    return std::shared_ptr<InferenceRuntime>(new InferenceRuntime(std::make_unique<Impl>()));
  } catch (const Ort::Exception& e) {
    return fail(std::string("cannot start ONNX Runtime: ") + e.what());
  }
}

}  // namespace workzone
