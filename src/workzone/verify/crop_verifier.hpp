#pragma once
// The learned crop verifier: a small CNN classifies each detector proposal (a square crop around its box,
// plus the box's size and position in the frame) as one work-zone object class or background. A proposal
// becomes a detection of the most probable work-zone class, scored with that class's probability, so
// c_yolo is a mean of probabilities. Proposals are tracked from frame to frame and re-classified only
// every `reverify_s` or when their box grows or shrinks, which keeps the per-frame cost small.
//
// The model (tools/crop_verifier/train.py) comes with a card (YAML) naming its classes, their ROADWork names
// and the crop geometry; src and the training tools cut crops the same way (crop_square).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/core/inference_runtime.hpp"
#include "workzone/core/result.hpp"
#include "workzone/core/types.hpp"
#include "workzone/verify/crop_verifier_config.hpp"

namespace workzone {

/// The model's contract, read from its card.
struct CropVerifierCard {
  int input = 32;         // crops are input x input pixels
  double context = 1.25;  // crop side = context * max(box w, h) ...
  double min_side = 8.0;  // ... at least this many pixels
  int fill = 114;         // grey where the crop leaves the frame
  struct Class {
    std::string name;      // the model's own name ("cone", "background")
    std::string roadwork;  // the ROADWork class a detection becomes; empty for background
  };
  std::vector<Class> classes;  // in output order
  // The proposal's class is a one-hot feature over these names (empty = the model takes no such feature).
  std::vector<std::string> proposal_classes;
  /// Features per crop: 4 box features, the proposal's score, then the one-hot.
  std::size_t feature_count() const { return 5 + proposal_classes.size(); }
};

/// Loads a card; errors name the file and the problem.
Result<CropVerifierCard> load_crop_verifier_card(const std::string& path);

/// The crop the model sees: a square around `box` (8-bit BGR, card.input x card.input).
cv::Mat crop_square(const cv::Mat& frame_bgr, const cv::Rect2f& box, const CropVerifierCard& card);
/// The features next to the pixels: h / H, log(h / w), centre row / H, bottom row / H, the proposal's own
/// score, and the one-hot of its class over card.proposal_classes (all zero for another class name).
std::vector<float> proposal_features(const Detection& proposal, cv::Size frame, const CropVerifierCard& card);

/// Where the shipped model lives (models/crop_verifier/ of the installation).
std::string default_crop_verifier_dir();

/// Which class names the verifier re-scores: every class the model knows, plus the cue detector's own
/// channelization names it folds together (Tubular Marker is a channelizer like Vertical Panel).
bool verifies_class(const std::string& class_name);

struct CropVerifierStats {
  std::int64_t frames = 0;
  std::int64_t proposals = 0;
  std::int64_t classified = 0;  // crops that went through the model (the rest reused a track's result)
  std::int64_t rejected = 0;    // proposals below min_probability
};

class CropVerifier {
 public:
  /// Resolves model and card paths (defaults: the shipped model), loads and checks both.
  static Result<std::unique_ptr<CropVerifier>> create(std::shared_ptr<InferenceRuntime> runtime,
                                                      const CropVerifierConfig& config);
  ~CropVerifier();

  /// One frame's proposals -> its detections. Proposals of classes the verifier does not judge (regulatory
  /// sign proposals for OCR) pass through unchanged. Frames of one drive in order; reset() between drives.
  Result<std::vector<Detection>> step(const cv::Mat& frame_bgr, const std::vector<Detection>& proposals,
                                      double time_sec);
  void reset();

  std::string name() const;  // "onnx:crop_verifier.onnx"
  const CropVerifierCard& card() const;
  const CropVerifierStats& stats() const;

  struct Impl;

 private:
  explicit CropVerifier(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace workzone
