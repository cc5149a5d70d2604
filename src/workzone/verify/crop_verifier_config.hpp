#pragma once
#include <string>
#include <type_traits>

namespace workzone {

inline constexpr const char* kCropVerifierAuto = "auto";
inline constexpr const char* kCropVerifierNone = "none";
inline constexpr const char* kCropVerifierOnnx = "onnx";
inline constexpr const char* kCropVerifierScoreProbability = "probability";
inline constexpr const char* kCropVerifierScoreVeto = "veto";

/// The learned crop verifier (verify/crop_verifier.hpp): a small CNN that says which work-zone object each
/// detector proposal is, or background; its probability becomes the detection's score.
struct CropVerifierConfig {
  // "auto" (default): the shipped model (models/crop_verifier/) when the cue detector runs on video, none
  //   with an ONNX detector (its scores are its own) and for replayed perception (already verified).
  // "none": the detector's own scores. "onnx": the model below (or the shipped one when it is empty).
  std::string type = kCropVerifierAuto;
  // Model and its card (classes, crop geometry); "" = models/crop_verifier/crop_verifier.{onnx,yaml} of the
  // installation. tools/crop_verifier/train.py makes both.
  std::string model;
  std::string card;
  // Operating point: a proposal becomes a detection when its most probable work-zone class has at least this
  // probability (averaged over the proposal's track). Chosen by leave-one-clip-out cross-validation
  // (tools/crop_verifier/cv.py, docs/results.md).
  double min_probability = 0.2;
  // "probability": a detection is the most probable work-zone class, scored with its probability.
  // "veto": the proposal keeps its own class and score when the model calls it a device (1 - P(background)
  //   >= min_probability) and is dropped otherwise.
  std::string score = kCropVerifierScoreProbability;
  // A tracked proposal is classified again after this long, or when its box height changed by more than
  // `regrow_ratio`; in between it keeps its track's probabilities (the per-frame cost stays small).
  double reverify_s = 0.5;
  double regrow_ratio = 1.3;
  // A proposal continues a track when their boxes overlap by at least this IoU.
  double track_iou = 0.4;
  // Probabilities of a track are the mean of its last this-many classifications.
  int track_history = 3;
  int threads = 1;  // ONNX Runtime intra-op threads
  // The cue detector's min_score while the verifier judges its proposals: lower than its own 0.2, since the
  // verifier rejects what the colour tests let through (the verifier was trained and cross-validated on
  // proposals down to 0.1).
  double proposal_min_score = 0.10;
};

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, CropVerifierConfig> {
  v.choice("type", c.type, {kCropVerifierAuto, kCropVerifierNone, kCropVerifierOnnx},
           "auto = on with the cue detector on video, off with an ONNX detector and for replays; none; onnx");
  v.text("model", c.model,
         "The verifier's ONNX model; empty = the shipped models/crop_verifier/crop_verifier.onnx");
  v.text("card", c.card,
         "The model's card (classes, crop geometry); empty = crop_verifier.yaml next to the model");
  v.number("min_probability", c.min_probability, 0.0, 1.0,
           "A proposal becomes a detection when its best work-zone class is at least this probable");
  v.choice(
      "score", c.score, {kCropVerifierScoreProbability, kCropVerifierScoreVeto},
      "probability: the class and its probability; veto: the proposal's own class and score, kept when the "
      "model calls it a device");
  v.number("reverify_s", c.reverify_s, 0.0, 60.0,
           "A tracked proposal is classified again after this many seconds");
  v.number("regrow_ratio", c.regrow_ratio, 1.0, 10.0,
           "... or when its box height changed by more than this factor since its last classification");
  v.number("track_iou", c.track_iou, 0.01, 1.0,
           "A proposal continues a track when their boxes overlap this much");
  v.integer("track_history", c.track_history, 1, 100,
            "A track's probabilities are the mean of its last this-many classifications");
  v.integer("threads", c.threads, 1, 64, "ONNX Runtime intra-op threads");
  v.number("proposal_min_score", c.proposal_min_score, 0.0, 1.0,
           "The cue detector's min_score while the verifier judges its proposals");
}

}  // namespace workzone
