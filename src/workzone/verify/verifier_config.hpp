#pragma once
#include <string>
#include <type_traits>

#include "workzone/verify/context_verifier.hpp"

namespace workzone {

inline constexpr const char* kClipScoreCosine = "cosine";
inline constexpr const char* kClipScoreSigmoidDiff = "sigmoid_diff";

struct ClipVerifierConfig {
  // Image encoder ONNX: input [1, 3, 224, 224] float32 (batch may be dynamic), output [1, D] embedding.
  // tools/export_clip.py exports OpenCLIP ViT-B-32 (openai) where torch and open_clip are installed.
  std::string image_encoder;
  // JSON {"dim": D, "positive": [{"prompt": "...", "embedding": [D floats]}, ...], "negative": [...]}; each
  // side's prompt embeddings are L2-normalised, averaged and renormalised (tools/export_clip.py writes it).
  std::string text_embeddings;
  // "cosine": the paper's C_CLIP = cos(image, positive) (clamped to [0, 1]; negative prompts unused).
  //   Real ViT-B-32 image-text cosines sit around 0.2-0.35, so with fusion.yolo_weight 0.6 the fused score
  //   is at most 0.6 * c_yolo + 0.14 and entry 0.70 needs c_yolo >= 0.93: the paper's conservative fusion.
  // "sigmoid_diff": the reference implementation's sigmoid(k * (cos_pos - cos_neg)); 0.5 = undecided,
  //   so a frame CLIP cannot tell apart neither helps nor hurts much. The better-behaved choice for tuning.
  std::string score = kClipScoreSigmoidDiff;
  // Slope of sigmoid_diff. The reference uses 3; cosine differences are small (|diff| < 0.1 typically), so
  // a larger k (5-10) spreads the scores further from 0.5.
  double k = 3.0;
  int threads = 1;  // ONNX Runtime intra-op threads for the encoder
};

inline constexpr const char* kVerifierAuto = "auto";
inline constexpr const char* kVerifierNone = "none";
inline constexpr const char* kVerifierClip = "clip";
inline constexpr const char* kVerifierContext = "context";

struct VerifierConfig {
  // "none": no verification, c_clip stays empty and the fusion uses c_yolo alone.
  // "clip": ClipVerifier with the files below (no CLIP weights ship with workzone).
  // "context": the model-free ContextVerifier (verify/context_verifier.hpp), measured to help the cue
  //   detector (development clips: frame accuracy 0.761 -> 0.793, the same INSIDE events).
  // "auto" (default): "context" when the cue detector runs on video, "none" with an ONNX detector (its
  //   verifier should be calibrated with it) and for replayed perception (a trace may come from anywhere,
  //   as for `preset: auto`). The run summary names the verifier that ran.
  std::string type = kVerifierAuto;
  // Verification runs only when c_yolo > fusion.clip_gate and at most every k-th processed frame; frames in
  // between reuse the last score. 3 is the reference Jetson app's cadence; 1 verifies every gated frame.
  int every_n_frames = 3;
  ClipVerifierConfig clip;
  ContextVerifierConfig context;
};

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, ClipVerifierConfig> {
  v.text("image_encoder", c.image_encoder,
         "CLIP image encoder ONNX: [1, 3, 224, 224] float32 in, [1, D] embedding out");
  v.text("text_embeddings", c.text_embeddings,
         "JSON with the positive and negative prompt embeddings (tools/export_clip.py writes it)");
  v.choice("score", c.score, {kClipScoreCosine, kClipScoreSigmoidDiff},
           "cosine = cos(image, positive prompts) (the paper); sigmoid_diff = sigmoid(k x (cos_pos - "
           "cos_neg)) (the reference)");
  v.number("k", c.k, 0.01, 1000.0, "Slope of sigmoid_diff");
  v.integer("threads", c.threads, 1, 64, "ONNX Runtime intra-op threads for the encoder");
}

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, VerifierConfig> {
  v.choice("type", c.type, {kVerifierAuto, kVerifierNone, kVerifierClip, kVerifierContext},
           "auto = context when the cue detector runs on video, else none; none, clip (needs the files "
           "below) or context");
  v.integer("every_n_frames", c.every_n_frames, 1, 10000,
            "Verify at most every n-th processed frame; frames in between reuse the last score");
  v.section(
      "clip", [&](auto& s) { visit_fields(s, c.clip); },
      "CLIP scene verification (no CLIP weights ship with workzone)");
  v.section(
      "context", [&](auto& s) { visit_fields(s, c.context); },
      "The model-free context verifier: orange in the lateral ground wedges, channelization alongside");
}

}  // namespace workzone
