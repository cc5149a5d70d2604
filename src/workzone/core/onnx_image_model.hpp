#pragma once
// One ONNX model with float inputs (an image [N, 3, H, W], optionally followed by per-image side inputs)
// and a single float output, on the shared InferenceRuntime. The image-level stages (CLIP verifier, scene
// classifier) and the crop verifier check the shapes against what they need.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "workzone/core/inference_runtime.hpp"
#include "workzone/core/result.hpp"

namespace workzone {

/// "[1, 3, 224, 224]"; -1 marks a dynamic dimension.
std::string shape_text(const std::vector<std::int64_t>& shape);

struct ModelOutput {
  std::vector<float> values;
  std::vector<std::int64_t> shape;
};

/// One input tensor of a run: data (read, not copied) and its shape.
struct ModelInput {
  std::vector<float>* data = nullptr;
  std::vector<std::int64_t> shape;
};

class OnnxImageModel {
 public:
  /// Loads `path` ("<role> model not found: <path>" when absent). Refuses models that do not have exactly
  /// `inputs` float inputs and one float output.
  static Result<OnnxImageModel> load(std::shared_ptr<InferenceRuntime> runtime, const std::string& path,
                                     int threads, const std::string& role, int inputs = 1);
  OnnxImageModel(OnnxImageModel&&) noexcept;
  OnnxImageModel& operator=(OnnxImageModel&&) noexcept;
  ~OnnxImageModel();

  /// As declared by the model; -1 for dynamic dimensions. input_shape() is the first input's.
  const std::vector<std::int64_t>& input_shape() const;
  const std::vector<std::vector<std::int64_t>>& input_shapes() const;
  const std::vector<std::int64_t>& output_shape() const;
  const std::string& path() const;

  /// Runs on one tensor of `shape` (data is read, not copied).
  Result<ModelOutput> run(std::vector<float>& input, const std::vector<std::int64_t>& shape);
  /// Runs on one tensor per model input, in the model's input order.
  Result<ModelOutput> run(const std::vector<ModelInput>& inputs);

  struct Impl;

 private:
  explicit OnnxImageModel(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace workzone
