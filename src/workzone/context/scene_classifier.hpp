#pragma once
// Scene-context classification (highway / urban / suburban) of one frame.
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/context/scene_context_config.hpp"
#include "workzone/core/inference_runtime.hpp"
#include "workzone/core/result.hpp"

namespace workzone {

struct SceneClassification {
  std::string label;                  // the most probable label
  double probability = 0.0;           // its softmax probability
  std::vector<double> probabilities;  // per label, in names-file order
};

class SceneClassifier {
 public:
  virtual ~SceneClassifier() = default;
  virtual std::string name() const = 0;  // e.g. "onnx:scene.onnx"
  virtual const std::vector<std::string>& labels() const = 0;
  virtual Result<SceneClassification> classify(const cv::Mat& frame_bgr) = 0;
};

/// Labels from a names file: a YAML list or `names:` mapping (as for the detector), or one label per line
/// (blank lines and lines starting with '#' skipped). Every label must be one of kSceneContexts.
Result<std::vector<std::string>> load_scene_labels(const std::string& path);

/// Numerically stable softmax.
std::vector<double> softmax(const std::vector<float>& logits);

/// ResNet-18-style classifier on ONNX Runtime: input [1, 3, 224, 224] (batch and side may be dynamic),
/// ImageNet mean/std, output [1, N] logits with N = number of labels in config.names.
Result<std::unique_ptr<SceneClassifier>> make_onnx_scene_classifier(std::shared_ptr<InferenceRuntime> runtime,
                                                                    const SceneContextConfig& config);

}  // namespace workzone
