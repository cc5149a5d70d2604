#pragma once
// Training-free work-zone cue detector: the default Detector when no model is configured.
//
// It finds the devices the MUTCD (Part 6) makes distinctive on purpose: fluorescent orange with white
// retro-reflective bands (cones, drums, vertical panels, barricades, tubular markers), orange diamond
// warning signs, amber LED arrow boards on dark panels, fluorescent yellow-green high-visibility garments
// and yellow construction equipment. Colour alone is not enough (brick, red cars, tail lights, autumn
// leaves), so every candidate must also pass geometry tests (aspect, fill, stripe bands, diamond profile,
// ground contact below the horizon, height consistent with its image row) and persist over a few frames.
//
// Score semantics (what downstream sees as a YOLO-like confidence):
//   score = colour_quality * size_quality * geometry_quality * persistence
// each factor in [0, 1]. 1.0 means every test passes with margin: saturated MUTCD colour, at least
// ~12 px tall at processing resolution, the class shape clearly present, seen for `persist_frames`
// frames. 0.5 means the candidate passes the hard tests but only marginally on the soft ones (small,
// washed out, ambiguous shape, or just appeared): treat it as "about even odds". Nothing below
// `min_score` is emitted. Scores are designed so that one close, clear device of a group drives that
// group's term of c_yolo to ~0.9-1.0; the cue preset (kCueTemporalPreset) weighs the groups by how
// reliable this detector is in each.
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/core/result.hpp"
#include "workzone/core/types.hpp"
#include "workzone/detect/detector.hpp"
#include "workzone/temporal/temporal_config.hpp"

namespace workzone {

struct CueDetectorConfig {
  // Frames are analysed at this width (aspect kept). 360 halves a 722 px frame: cones 10 m ahead are
  // still ~10 px tall, and it keeps the detector under the 8 ms budget. Raise for far-away devices.
  int process_width = 360;
  // Assumed horizon row as a fraction of image height (dash cams sit close to 0.5). Ground devices must
  // touch the ground below it; their height is compared with their distance below it.
  double horizon_frac = 0.50;

  // Fluorescent orange (OpenCV HSV, H in [0,179]). In sun MUTCD orange measures H 3-15, S 150-240; in
  // shade dash cams shift it to red (H 174-179, V down to ~70), so the range wraps through 0 from
  // orange_red_h_lo. Sunlit brick measures S ~130, so colour alone no longer excludes it at s_min 125: the
  // size, ground-contact and shape tests do (facade fragments are too small for their row, facades too
  // large). 125 was chosen over 145 on the development clips: INSIDE recall 5/10 vs 2/10 with default
  // temporal thresholds, negatives unchanged (no activation). Red cars share the red end; shape tests and
  // the hue-quality factor keep them out.
  int orange_red_h_lo = 174;
  int orange_h_hi = 18;
  int orange_s_min = 125;
  int orange_v_min = 65;
  // Retro-reflective white bands between orange bands (low saturation, bright).
  int white_s_max = 70;
  int white_v_min = 150;
  // Fluorescent yellow-green high-visibility garments (ANSI 107). Lawns and foliage sit at higher hue and
  // lower saturation; lower s_min/v_min only with care.
  // Measured: vests H 36-40, S ~220, V ~200 in sun (shaded vests far lower); sunlit yellow leaves H ~29;
  // lawns S < 100. The shape and horizon-row tests reject foliage that passes colour.
  int lime_h_lo = 31;
  int lime_h_hi = 46;
  int lime_s_min = 120;
  int lime_v_min = 110;
  // Construction yellow (excavators, skid steers, mixers). Taxis and school buses share it; the area and
  // ground tests keep most of them out, persistence the rest.
  // Measured: a shaded skid steer H 18-21, S ~150, V ~80.
  int yellow_h_lo = 18;
  int yellow_h_hi = 30;
  int yellow_s_min = 140;
  int yellow_v_min = 70;
  // Amber LED pixels of arrow boards / message boards: very bright, on a dark panel.
  int amber_v_min = 215;
  int panel_v_max = 90;

  // Candidates must be seen this many consecutive-ish frames (a miss of up to `max_missed` frames is
  // forgiven) before they reach full score; one frame alone scores half. 3 frames = 0.1 s at 30 fps.
  int persist_frames = 3;
  int max_missed = 2;
  // Detections below this score are not emitted (the same role as YOLO's confidence threshold).
  double min_score = 0.20;
  // Emits white rectangular regulatory-sign proposals ("Regulatory Sign", no cue group) for OCR.
  bool emit_regulatory_signs = true;

  // Low light: frames whose mean V (0-255) is below this are enhanced with CLAHE on V and analysed with
  // the night thresholds below. The reference's Jetson app uses 60.
  double night_v_threshold = 60.0;
  double clahe_clip_limit = 3.0;
  int clahe_tile = 8;
  // At night retro-reflective and fluorescent surfaces lose saturation under headlights; these replace
  // the day minima for S and V of orange and lime when the frame is dark.
  int night_s_min = 110;
  int night_v_min = 70;
};

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, CueDetectorConfig> {
  v.integer("process_width", c.process_width, 64, 4096,
            "Frames are analysed at this width (aspect kept); raise it for far-away devices");
  v.number("horizon_frac", c.horizon_frac, 0.1, 0.9, "Assumed horizon row as a fraction of the image height");
  v.integer("orange_red_h_lo", c.orange_red_h_lo, 0, 180,
            "Fluorescent orange: lowest hue of its red end (OpenCV HSV, H 0-179; the range wraps through 0)");
  v.integer("orange_h_hi", c.orange_h_hi, 0, 179, "Fluorescent orange: highest hue");
  v.integer("orange_s_min", c.orange_s_min, 0, 255, "Fluorescent orange: minimum saturation");
  v.integer("orange_v_min", c.orange_v_min, 0, 255, "Fluorescent orange: minimum value (brightness)");
  v.integer("white_s_max", c.white_s_max, 0, 255, "Retro-reflective white bands: maximum saturation");
  v.integer("white_v_min", c.white_v_min, 0, 255, "Retro-reflective white bands: minimum value");
  v.integer("lime_h_lo", c.lime_h_lo, 0, 179, "High-visibility yellow-green garments: lowest hue");
  v.integer("lime_h_hi", c.lime_h_hi, 0, 179, "High-visibility yellow-green garments: highest hue");
  v.integer("lime_s_min", c.lime_s_min, 0, 255, "High-visibility yellow-green garments: minimum saturation");
  v.integer("lime_v_min", c.lime_v_min, 0, 255, "High-visibility yellow-green garments: minimum value");
  v.integer("yellow_h_lo", c.yellow_h_lo, 0, 179, "Construction-equipment yellow: lowest hue");
  v.integer("yellow_h_hi", c.yellow_h_hi, 0, 179, "Construction-equipment yellow: highest hue");
  v.integer("yellow_s_min", c.yellow_s_min, 0, 255, "Construction-equipment yellow: minimum saturation");
  v.integer("yellow_v_min", c.yellow_v_min, 0, 255, "Construction-equipment yellow: minimum value");
  v.integer("amber_v_min", c.amber_v_min, 0, 255,
            "Amber LED pixels of arrow boards and message boards: minimum value");
  v.integer("panel_v_max", c.panel_v_max, 0, 255, "The dark panel around LED pixels: maximum value");
  v.integer("persist_frames", c.persist_frames, 1, 100,
            "Frames a candidate must be seen to reach its full score (one frame alone scores half)");
  v.integer("max_missed", c.max_missed, 0, 100, "Missed frames forgiven within a candidate's persistence");
  v.number("min_score", c.min_score, 0.0, 1.0, "Detections below this score are not emitted");
  v.flag("emit_regulatory_signs", c.emit_regulatory_signs,
         "Emit white rectangular \"Regulatory Sign\" proposals for the speed reader (they count toward no "
         "cue group)");
  v.number("night_v_threshold", c.night_v_threshold, 0.0, 255.0,
           "Frames whose mean value (0-255) is below this are night frames: CLAHE and the night minima");
  v.number("clahe_clip_limit", c.clahe_clip_limit, 0.1, 100.0,
           "Night frames: CLAHE clip limit on the value channel");
  v.integer("clahe_tile", c.clahe_tile, 1, 64, "Night frames: CLAHE tile grid size");
  v.integer("night_s_min", c.night_s_min, 0, 255,
            "Night frames: minimum saturation of orange and lime (replaces the day minima)");
  v.integer("night_v_min", c.night_v_min, 0, 255, "Night frames: minimum value of orange and lime");
}

/// Temporal preset for this detector with the learned crop verifier (`preset: cue`, and what `preset: auto`
/// selects when the cue detector runs). Detections are the verifier's class probabilities (verify/
/// crop_verifier.hpp), so c_yolo is a mean of probabilities over the four groups, and the scene verifier's
/// "alongside" term (devices near and to the side) carries much of the INSIDE evidence.
/// Chosen by leave-one-clip-out cross-validation on the labelled shared clips (tools/crop_verifier/cv.py
/// --grid fusion, docs/results.md): for each clip, fold models trained without it and parameters chosen on the
/// other nine; held-out mean frame accuracy 0.678, every zone but one entered, no activation on the freeway
/// clips. These values are the ones the same search picks on all ten clips. Floors, not fitted: an
/// activation needs c_ema >= 0.05 and a detection >= 0.2 probable (the labelled freeway is only 17 s long).
/// ema_beta 0.0328 is a 1 s time constant at 30 fps.
struct CueTemporalPreset {
  FusionConfig fusion{.clip_gate = 0.15, .yolo_weight = 0.45, .ema_beta = 0.0328};
  StateMachineConfig state_machine{.approach_threshold = 0.05,
                                   .entry_threshold = 0.20,
                                   .exit_threshold = 0.05,
                                   .outside_confirm_s = 3.0,
                                   .approach_timeout_s = 40.0};
  double channelization_weight = 1.0;
  double signage_weight = 1.0;
  double equipment_weight = 0.25;
  double personnel_weight = 0.25;
  double crowd_gain = 0.25;
};
inline constexpr CueTemporalPreset kCueTemporalPreset{};

/// kCueTemporalPreset's cue scoring, keyed by the default cue group names.
inline CueScoringConfig cue_preset_scoring() {
  const CueTemporalPreset& p = kCueTemporalPreset;
  return CueScoringConfig{.group_weights = {{"channelization", p.channelization_weight},
                                            {"signage", p.signage_weight},
                                            {"equipment", p.equipment_weight},
                                            {"personnel", p.personnel_weight}},
                          .crowd_gain = p.crowd_gain};
}

/// Class name of white rectangular regulatory sign proposals (speed limits for OCR). It belongs to no cue
/// group, so it never raises c_yolo.
inline constexpr const char* kRegulatorySignClass = "Regulatory Sign";

/// Checks ranges that visit_fields cannot express (lo <= hi pairs).
Status validate(const CueDetectorConfig& config);

/// Stateful per drive: candidates are tracked across frames, so feed one drive's frames in order and call
/// reset() (or make a new detector) between drives. Not thread-safe.
class CueDetector : public Detector {
 public:
  explicit CueDetector(CueDetectorConfig config = {});
  ~CueDetector() override;
  CueDetector(CueDetector&&) noexcept;
  CueDetector& operator=(CueDetector&&) noexcept;

  static Result<std::unique_ptr<CueDetector>> create(const CueDetectorConfig& config);

  Result<std::vector<Detection>> detect(const cv::Mat& bgr) override;
  std::string name() const override { return "cue"; }

  /// Forgets all tracks (start of a new drive).
  void reset();
  /// Whether the last frame was treated as low-light (enhanced, night thresholds), and its mean V.
  bool last_frame_night() const;
  double last_mean_v() const;
  const CueDetectorConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace workzone
