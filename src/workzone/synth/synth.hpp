#pragma once
// `workzone synth`: a rendered drive plus what a perfect (or realistically noisy) observer would report
// about it — the state ground truth and a replayable perception trace. The clips are the project's demo
// and its end-to-end test material.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "workzone/core/result.hpp"
#include "workzone/core/types.hpp"
#include "workzone/synth/random.hpp"
#include "workzone/synth/render.hpp"
#include "workzone/synth/scenario.hpp"

namespace workzone::synth {

/// Ground-truth states come from the geometry, per work zone (see ground_truth_states):
struct GroundTruthConfig {
  // APPROACHING starts when an advance warning sign of the zone is first at least this tall on screen
  // (clipped to the frame). 12 px is about where a person reads "a sign is there" at 960x540; lower it for
  // earlier APPROACHING (scaled with the frame height: the value is for 540 rows).
  double approach_sign_px = 12.0;
  // When a zone has no END ROAD WORK sign, EXITING lasts this long after the last channelizing device.
  double exit_tail_s = 3.0;
};

/// How the rendered boxes become detections.
struct TraceConfig {
  // Pixel sizes are for 540 rows and scale with the frame height, so a clip means the same at any size.
  // A 640-input YOLO sees a 960x540 frame at 2/3 scale; below ~8 px it reports next to nothing.
  double min_box_px = 8.0;
  double min_visible_fraction = 0.3;  // objects cut by the frame border more than this are not reported
  // Score grows with apparent height h (px): score_max * (1 - exp(-h / score_size_px)), so far objects
  // score low like a real detector's (h = 10 px -> 0.40, 20 px -> 0.65, 50 px -> 0.90).
  double score_max = 0.95;
  double score_size_px = 18.0;
};

/// Detector imperfections. All zero gives the clean trace (the rendered boxes with size-based scores).
struct NoiseConfig {
  double miss = 0.1;              // probability that a visible object is not reported in a frame
  double false_positives = 0.02;  // mean false detections per frame (Poisson), random class and box
  double jitter = 0.05;           // std of additive Gaussian score noise
  double box_jitter = 0.02;       // std of box edge noise as a fraction of the box size
  static NoiseConfig none() { return {0.0, 0.0, 0.0, 0.0}; }
};

std::int64_t frame_count(const Scenario& scenario, double fps);

/// Per-frame ground truth, one entry per frame:
///   APPROACHING from the first frame on which an advance warning sign of a zone is visible and at least
///     approach_sign_px tall, until the car (camera plane) reaches the zone's first channelizing device;
///   INSIDE while the camera is between the first and the last channelizing device (inclusive of the first);
///   EXITING from passing the last device until passing the END ROAD WORK sign (or exit_tail_s later when
///     the zone has none);
///   OUTSIDE otherwise. Where zones overlap, INSIDE > EXITING > APPROACHING.
std::vector<ZoneState> ground_truth_states(const Scenario& scenario, const Camera& camera, double fps,
                                           const GroundTruthConfig& config);

/// The reference annotation layout: {clip_name: {"approaching": [[s, e], ...], "inside": ..., "exiting": ...,
/// "outside": ...}} with inclusive frame ranges that together cover every frame exactly once.
nlohmann::json ground_truth_json(const std::vector<ZoneState>& states, const std::string& clip_name);

/// Produces the perception record of any frame; each frame has its own random stream, so records do not
/// depend on which other frames were generated (or whether video was rendered).
class TraceGenerator {
 public:
  TraceGenerator(const Scenario& scenario, const Camera& camera, const TraceConfig& trace,
                 const NoiseConfig& noise);
  FramePerception frame(std::int64_t index, double fps) const;
  /// The noise-free detections (what `frame` perturbs).
  std::vector<Detection> clean_detections(double t) const;

 private:
  const Scenario& scenario_;
  Camera camera_;
  TraceConfig trace_;
  NoiseConfig noise_;
};

/// Ground truth of the speed-limit material: every speed sign (kind, value, whether it is a legal limit,
/// its box on every frame it is visible, the first frame its characters are legible) and the legally
/// posted limit over time (in force from passing a regulatory sign until the next one or the END ROAD
/// WORK sign). Characters count as legible from `legible_px` tall (for 540 rows, scaled).
nlohmann::json speed_truth_json(const Scenario& scenario, const Camera& camera, double fps,
                                double legible_px = 8.0);
/// Whether the scenario has any speed-limit sign (speed_truth.json is written only then).
bool has_speed_signs(const Scenario& scenario);

struct SynthConfig {
  ScenarioConfig scenario;
  int width = 960;
  int height = 540;
  double fps = 30.0;
  bool write_video = true;  // false: trace + ground truth + scenario only (fast)
  std::string clip_name = "drive.mp4";
  int snapshot_every = 0;  // > 0: also write every k-th frame as frame_NNNNN.png (for looking at frames)
  RenderConfig render;
  TraceConfig trace;
  NoiseConfig noise;
  GroundTruthConfig ground_truth;
};

struct SynthSummary {
  std::int64_t frames = 0;
  double render_seconds = 0.0;  // drawing only (excludes encoding), for the rendering-speed figure
  double total_seconds = 0.0;
  std::array<std::int64_t, 4> frames_in_state{};  // indexed by ZoneState
};

/// The rendering a preset implies: speed-degraded draws one of blur / rain / night / glare (or blur with
/// one of the others) from the seed; every other preset is the clean default.
RenderConfig speed_render_preset(const std::string& scenario_name, std::uint32_t seed);
/// The degradations a rendering applies, for tables per condition: "blur", "rain+blur", "night", ... or
/// "clear". Blur counts from 0.9 px: rain's own 0.7 px is part of rain.
std::string render_condition(const RenderConfig& render);
/// The rendering as JSON (speed_truth.json's "render"), with its condition label.
nlohmann::json render_json(const RenderConfig& render);

Status validate(const SynthConfig& config);

/// Writes <out_dir>/{drive.mp4 (unless !write_video), ground_truth.json, perception.jsonl, scenario.json},
/// plus speed_truth.json when the scenario has speed signs.
Result<SynthSummary> run_synth(const SynthConfig& config, const std::string& out_dir);

}  // namespace workzone::synth
