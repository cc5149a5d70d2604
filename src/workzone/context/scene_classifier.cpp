#include "workzone/context/scene_classifier.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <yaml-cpp/yaml.h>

#include "workzone/core/image_tensor.hpp"
#include "workzone/core/onnx_image_model.hpp"
#include "workzone/detect/roadwork_classes.hpp"

namespace workzone {
namespace {

constexpr int kSide = 224;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

class OnnxSceneClassifier : public SceneClassifier {
 public:
  OnnxSceneClassifier(OnnxImageModel model, std::vector<std::string> labels, ImageTensorSpec spec)
      : model_(std::move(model)), labels_(std::move(labels)), spec_(spec) {}

  std::string name() const override {
    return "onnx:" + std::filesystem::path(model_.path()).filename().string();
  }
  const std::vector<std::string>& labels() const override { return labels_; }

  Result<SceneClassification> classify(const cv::Mat& frame_bgr) override {
    if (frame_bgr.empty() || frame_bgr.type() != CV_8UC3)
      return fail("scene classifier input must be a non-empty 8-bit BGR image");
    image_to_tensor(frame_bgr, spec_, blob_);
    auto out = model_.run(blob_, {1, 3, kSide, kSide});
    if (!out) return tl::unexpected(out.error());
    if (out->values.size() != labels_.size())
      return fail(model_.path() + ": scene classifier output " + shape_text(out->shape) + " has " +
                  std::to_string(out->values.size()) + " logits but the names file has " +
                  std::to_string(labels_.size()) + " labels");
    SceneClassification c;
    c.probabilities = softmax(out->values);
    const auto best =
        std::max_element(c.probabilities.begin(), c.probabilities.end()) - c.probabilities.begin();
    c.label = labels_[static_cast<std::size_t>(best)];
    c.probability = c.probabilities[static_cast<std::size_t>(best)];
    return c;
  }

 private:
  OnnxImageModel model_;
  std::vector<std::string> labels_;
  ImageTensorSpec spec_;
  std::vector<float> blob_;
};

}  // namespace

Result<std::vector<std::string>> load_scene_labels(const std::string& path) {
  if (path.empty()) return fail("scene_context.names is not set");
  if (!std::filesystem::is_regular_file(path)) return fail(path + ": scene-context names file not found");
  std::vector<std::string> labels;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception&) {
    root = YAML::Node();  // not YAML: read it as one label per line below
  }
  if (root.IsSequence() || root.IsMap()) {
    auto loaded = load_class_names(path);
    if (!loaded) return tl::unexpected(loaded.error());
    labels = std::move(*loaded);
  } else {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
      line = trim(line);
      if (!line.empty() && line[0] != '#') labels.push_back(line);
    }
  }
  if (labels.empty()) return fail(path + ": no labels in the scene-context names file");
  for (const std::string& l : labels) {
    if (std::none_of(kSceneContexts.begin(), kSceneContexts.end(), [&](const char* c) { return l == c; }))
      return fail(path + ": label '" + l + "' is not a scene context (highway, urban, suburban)");
  }
  return labels;
}

std::vector<double> softmax(const std::vector<float>& logits) {
  std::vector<double> p(logits.begin(), logits.end());
  if (p.empty()) return p;
  const double top = *std::max_element(p.begin(), p.end());
  double sum = 0.0;
  for (double& x : p) sum += (x = std::exp(x - top));
  for (double& x : p) x /= sum;
  return p;
}

Result<std::unique_ptr<SceneClassifier>> make_onnx_scene_classifier(std::shared_ptr<InferenceRuntime> runtime,
                                                                    const SceneContextConfig& config) {
  if (config.model.empty()) return fail("scene_context.model is not set");
  auto labels = load_scene_labels(config.names);
  if (!labels) return tl::unexpected(labels.error());
  auto model = OnnxImageModel::load(std::move(runtime), config.model, config.threads, "scene classifier");
  if (!model) return tl::unexpected(model.error());
  const auto& in = model->input_shape();
  const auto& out = model->output_shape();
  const auto fits = [](std::int64_t d, std::int64_t want) { return d == want || d < 0; };
  if (in.size() != 4 || !fits(in[0], 1) || in[1] != 3 || !fits(in[2], kSide) || !fits(in[3], kSide))
    return fail(config.model + ": scene classifier input " + shape_text(in) +
                " is not [1, 3, 224, 224] (batch and side may be dynamic)");
  if (out.size() != 2 || !fits(out[0], 1) || out[1] == 0)
    return fail(config.model + ": scene classifier output " + shape_text(out) +
                " is not [1, N] (one logit per label)");
  if (out[1] > 0 && static_cast<std::size_t>(out[1]) != labels->size())
    return fail(config.model + ": scene classifier output " + shape_text(out) + " has " +
                std::to_string(out[1]) + " logits but " + config.names + " has " +
                std::to_string(labels->size()) + " labels");
  ImageTensorSpec spec = imagenet_tensor_spec();
  spec.center_crop = config.resize == "center_crop";
  return std::unique_ptr<SceneClassifier>(
      std::make_unique<OnnxSceneClassifier>(std::move(*model), std::move(*labels), spec));
}

}  // namespace workzone
