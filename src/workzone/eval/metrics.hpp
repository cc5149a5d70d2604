#pragma once
// Per-video and summary metrics: the reference harness's definitions (reference-implementation §4.2),
// reproduced exactly, plus the paper's overlap event metrics, a transition-tolerance table, per-hour false
// activations and flicker. Every metric is documented in docs/metrics.md.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "workzone/eval/dataset.hpp"

namespace workzone::eval {

/// Metric name -> value; std::nullopt is the reference's None (written as JSON null).
using MetricMap = std::map<std::string, std::optional<double>>;

struct EvalOptions {
  int transition_tolerance_frames = 0;  // reference CLI default
  int min_event_overlap_frames = 1;     // inclusive overlap min(e) - max(s) + 1
  std::vector<int> tolerance_table = {0, 5, 15, 30};
};

/// Per-frame labels: 0 outside, 1 approaching, 2 inside, 3 exiting.
enum Label : std::uint8_t { kOut = 0, kApp = 1, kIn = 2, kExit = 3 };
inline constexpr const char* kStateNames[4] = {"outside", "approaching", "inside", "exiting"};

/// Paints `total_frames` labels in the reference order inside, exiting, approaching, outside (later
/// overwrites earlier), starting from outside. Unknown state names are not painted.
std::vector<std::uint8_t> paint_labels(const StateIntervals& states, std::int64_t total_frames);

/// Metrics of one video. `gt` must have at least one interval.
MetricMap evaluate_video(const StateIntervals& gt, const VideoPrediction& pred, const EvalOptions& options);

struct VideoResult {
  std::string video;
  std::optional<std::string> error;  // "empty_ground_truth" or "missing predictions or states"
  MetricMap metrics;
};

struct EvalReport {
  std::vector<VideoResult> videos;  // in GT key order
  MetricMap summary;                // <m>_mean, <m>_std, <m>_median, <m>_n, videos_evaluated, videos_total
};

EvalReport evaluate(const GroundTruth& gt, const Predictions& preds, const EvalOptions& options);

/// Summary of per-video maps: mean ignoring None, population std (0 for n = 1), median, n.
MetricMap summarise(const std::vector<const MetricMap*>& per_video);

/// Counts pooled over videos for dataset-level event F1 / false activations per hour (calibration).
struct PooledCounts {
  double pred_events = 0;      // predicted INSIDE events
  double pred_events_hit = 0;  // ... overlapping some GT INSIDE event
  double gt_events = 0;
  double gt_events_hit = 0;
  double false_activations = 0;        // rising edges of (gt outside and pred not outside), the reference's
  double false_activation_events = 0;  // predicted advisory runs overlapping no GT advisory run
  double pred_changes = 0;             // state changes in the predicted labels
  double gt_changes = 0;
  double seconds = 0;  // total_frames / fps
};
/// Adds one video's counts (uses `fps`, since replayed traces know their timing).
void accumulate_counts(const StateIntervals& gt, const StateIntervals& pred, double fps,
                       int min_event_overlap_frames, PooledCounts& counts);

struct PooledMetrics {
  std::optional<double> event_precision;  // paper-style overlap definitions, pooled
  std::optional<double> event_recall;
  std::optional<double> event_f1;
  double false_activations_per_hour = 0;        // from false_activation_events (the calibration constraint)
  double false_activation_onsets_per_hour = 0;  // the reference's onset count, per hour
  double flicker_per_min = 0;
  double gt_flicker_per_min = 0;
};
PooledMetrics pooled_metrics(const PooledCounts& counts);

}  // namespace workzone::eval
