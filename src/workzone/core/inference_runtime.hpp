#pragma once
// The process's one ONNX Runtime environment, shared by every model-backed stage (OCR, CLIP verifier,
// scene classifier). Without ONNX Runtime in the build, create() returns an error.
#include <memory>

#include "workzone/core/result.hpp"

namespace workzone {

/// Owns the process's one Ort::Env. Create it once (in main or the pipeline) and pass it to every
/// model-backed stage; ONNX Runtime's environment is process-wide and must outlive all sessions.
class InferenceRuntime {
 public:
  static Result<std::shared_ptr<InferenceRuntime>> create();
  ~InferenceRuntime();
  InferenceRuntime(const InferenceRuntime&) = delete;
  InferenceRuntime& operator=(const InferenceRuntime&) = delete;

  struct Impl;  // defined in inference_runtime_ort.hpp (ONNX Runtime builds only)
  Impl& impl() { return *impl_; }

 private:
  explicit InferenceRuntime(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace workzone
