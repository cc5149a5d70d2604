#pragma once
// Only for *_ort.cpp files: the Ort::Env behind InferenceRuntime.
#include <onnxruntime_cxx_api.h>

#include "workzone/core/inference_runtime.hpp"

namespace workzone {

struct InferenceRuntime::Impl {
  Ort::Env env{ORT_LOGGING_LEVEL_WARNING, "workzone"};
};

}  // namespace workzone
