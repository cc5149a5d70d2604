#pragma once
// The paper's CLIP scene verification on ONNX Runtime: an image-encoder ONNX plus precomputed text
// embeddings of positive and negative prompts (tools/export_clip.py makes both).
#include <memory>
#include <string>
#include <vector>

#include "workzone/core/inference_runtime.hpp"
#include "workzone/core/onnx_image_model.hpp"
#include "workzone/core/result.hpp"
#include "workzone/verify/scene_verifier.hpp"
#include "workzone/verify/verifier_config.hpp"

namespace workzone {

/// The prompt side of CLIP: per side, the mean of the L2-normalised prompt embeddings, renormalised.
struct TextEmbeddings {
  int dim = 0;
  std::vector<double> positive;  // unit vector
  std::vector<double> negative;  // unit vector; empty when the file lists no negative prompts
  std::vector<std::string> positive_prompts;
  std::vector<std::string> negative_prompts;
};

/// Loads the embeddings JSON; every problem is one error naming the file and the numbers involved.
Result<TextEmbeddings> load_text_embeddings(const std::string& path);

struct ClipScores {
  double cos_pos = 0.0;
  double cos_neg = 0.0;  // 0 when there are no negative prompts
  double score = 0.0;    // by ClipVerifierConfig::score, in [0, 1]
};

/// The configured score from the two cosines: cosine = clamp(cos_pos, 0, 1) (the paper's C_CLIP);
/// sigmoid_diff = 1 / (1 + exp(-k (cos_pos - cos_neg))) (the reference implementation).
double clip_score(const ClipVerifierConfig& config, double cos_pos, double cos_neg);

class ClipVerifier : public SceneVerifier {
 public:
  /// Checks the encoder's input ([1 or dynamic, 3, 224, 224], spatial dims may be dynamic) and output
  /// ([1 or dynamic, D]) shapes and that D matches the embeddings' dim.
  static Result<std::unique_ptr<ClipVerifier>> create(std::shared_ptr<InferenceRuntime> runtime,
                                                      const ClipVerifierConfig& config);
  ~ClipVerifier() override;

  std::string name() const override { return "clip"; }
  Result<double> verify(const cv::Mat& frame_bgr, const std::vector<Detection>& detections) override;

  /// Both cosines and the score for one frame.
  Result<ClipScores> scores(const cv::Mat& frame_bgr);
  /// The image embedding (L2-normalised) of one frame.
  Result<std::vector<double>> embed(const cv::Mat& frame_bgr);
  const TextEmbeddings& text() const { return text_; }

 private:
  ClipVerifier(ClipVerifierConfig config, TextEmbeddings text, OnnxImageModel model);

  ClipVerifierConfig config_;
  TextEmbeddings text_;
  OnnxImageModel model_;
  std::vector<float> blob_;
};

}  // namespace workzone
