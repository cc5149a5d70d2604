#pragma once
// Model-free scene verifier: the reference's orange-pixel context boost (reference-implementation §1.7),
// made robust, plus the evidence that the car is alongside channelization rather than approaching it.
//
// The reference counts orange pixels over the whole frame (ctx = sigmoid(30 * (ratio - 0.08))), so brick
// facades, orange cars ahead and autumn trees raise it as much as cones do. Here only the two lateral
// ground wedges count (below the horizon, outside the central lane ahead), where devices lining the lane
// sit and where facades, sky and the car in front do not; the hue/saturation window is the cue detector's
// MUTCD orange. The second term asks whether detected channelization is near and to the side: for each
// device, (bottom row's distance below the horizon, as a fraction of the ground band) x (lateral offset
// from the image centre, as a fraction of half the width); the maximum over devices. Far devices straight
// ahead score ~0, a cone passing at the edge of the frame ~1. On the labelled clips this "alongside" value
// averages 0.20 in APPROACHING frames and 0.49 in INSIDE frames.
//
// Measured on the labelled clips (cue detector, cue preset, fused above clip_gate 0.45 with yolo_weight
// 0.6, every 3rd frame; 2 folds as in tests/data/labels/README.md), mean frame accuracy, no verifier 0.761:
//   alongside term only (the default, pixel_weight 0)             0.793 (A 0.68 -> 0.73, B 0.84 -> 0.86)
//   wedge orange ratio only, k 60, centre 0.02 / 0.03              0.760 / 0.740
//   half and half                                                 0.763
//   the reference's k 30, centre 0.08 on the wedge ratio          0.695
// The wedge ratio separates work zones from ordinary road (median 0.03 inside zones, 0.001 on the
// no-work-zone clips) but hardly APPROACHING from INSIDE (0.012 vs 0.030), which is what the detector
// cannot tell; so the pixel term is off by default and kept for footage where the detector over-fires.
#include <type_traits>

#include "workzone/config/fields.hpp"
#include "workzone/detect/cue_detector.hpp"
#include "workzone/verify/scene_verifier.hpp"

namespace workzone {

struct ContextVerifierConfig {
  // Frames are analysed at this width (aspect kept); the pixel ratio needs no detail.
  int process_width = 160;
  double horizon_frac = 0.50;  // as the cue detector's; dash cams sit close to 0.5
  // Share of the width on each side that forms a lateral wedge; the centre (1 - 2 * this) is the road
  // ahead, where orange cars and tail lights are.
  double lateral_frac = 0.35;
  // pixel term = sigmoid(pixel_k * (wedge orange ratio - pixel_center)).
  double pixel_k = 60.0;
  double pixel_center = 0.03;
  // alongside term = sigmoid(alongside_k * (alongside - alongside_center)).
  double alongside_k = 8.0;
  double alongside_center = 0.45;
  // score = pixel_weight * pixel term + (1 - pixel_weight) * alongside term.
  double pixel_weight = 0.0;
};

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, ContextVerifierConfig> {
  v.integer("process_width", c.process_width, 32, 4096, "Frames are analysed at this width (aspect kept)");
  v.number("horizon_frac", c.horizon_frac, 0.05, 0.95,
           "Assumed horizon row as a fraction of the image height");
  v.number("lateral_frac", c.lateral_frac, 0.05, 0.5,
           "Share of the width on each side that forms a lateral ground wedge");
  v.number("pixel_k", c.pixel_k, 0.0, 1000.0,
           "Slope of the pixel term sigmoid(pixel_k x (wedge orange ratio - pixel_center))");
  v.number("pixel_center", c.pixel_center, 0.0, 1.0,
           "Wedge orange-pixel ratio at which the pixel term is 0.5");
  v.number("alongside_k", c.alongside_k, 0.0, 1000.0,
           "Slope of the alongside term sigmoid(alongside_k x (alongside - alongside_center))");
  v.number("alongside_center", c.alongside_center, 0.0, 1.0,
           "Alongside value (nearness x lateral offset of channelization) at which that term is 0.5");
  v.number("pixel_weight", c.pixel_weight, 0.0, 1.0,
           "Score = pixel_weight x pixel term + (1 - pixel_weight) x alongside term");
}

/// The two raw measurements behind the score (for tests and tuning).
struct ContextFeatures {
  double wedge_orange_ratio = 0.0;  // orange pixels / pixels of the two lateral ground wedges
  double alongside = 0.0;           // max over channelization detections of closeness x lateral offset
};

class ContextVerifier : public SceneVerifier {
 public:
  /// The orange window is the cue detector's (`detector.cue.orange_*`), so one tuning serves both.
  explicit ContextVerifier(ContextVerifierConfig config = {}, const CueDetectorConfig& colours = {});
  std::string name() const override { return "context"; }
  Result<double> verify(const cv::Mat& frame_bgr, const std::vector<Detection>& detections) override;
  /// `with_pixels` false skips the pixel measurement (wedge_orange_ratio stays 0).
  Result<ContextFeatures> features(const cv::Mat& frame_bgr, const std::vector<Detection>& detections,
                                   bool with_pixels = true);
  double score_of(const ContextFeatures& f) const;

 private:
  double wedge_orange_ratio(const cv::Mat& bgr);

  ContextVerifierConfig config_;
  int orange_red_h_lo_, orange_h_hi_, orange_s_min_, orange_v_min_;
  cv::Mat small_, hsv_, mask_, tmp_;  // reused buffers
};

}  // namespace workzone
