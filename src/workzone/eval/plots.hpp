#pragma once
// Evaluation figures drawn with OpenCV (no plotting dependency): per-video state bands with the
// confidence curves (the paper's confidence figure), the transition-tolerance curve, and a Pareto plot.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/core/result.hpp"
#include "workzone/eval/dataset.hpp"
#include "workzone/eval/metrics.hpp"
#include "workzone/temporal/temporal_config.hpp"

namespace workzone::eval {

/// GT and predicted state bands over frames, plus c_yolo / c_ema and the state-machine thresholds when the
/// timeline has those columns.
cv::Mat plot_video_timeline(const std::string& title, const StateIntervals& gt, const VideoPrediction& pred,
                            const StateMachineConfig& thresholds = {});

/// Transition precision / recall / accuracy (summary means) against the tolerance.
cv::Mat plot_tolerance_curve(const EvalReport& report, const EvalOptions& options);

struct ParetoPoint {
  double false_activations_per_hour = 0;
  double event_f1 = 0;
  bool highlighted = false;  // the chosen configuration
};
/// Event F1 against false activations per hour, with the constraint line and the Pareto front.
cv::Mat plot_pareto(const std::vector<ParetoPoint>& points, double max_false_activations_per_hour,
                    const std::string& title);

/// Writes `<out>/plots/<video>.png` for each evaluated video and `<out>/plots/transition_tolerance.png`.
Status write_eval_plots(const EvalReport& report, const GroundTruth& gt, const Predictions& preds,
                        const std::string& out_dir, const EvalOptions& options = {});

Status write_png(const cv::Mat& image, const std::string& path);

}  // namespace workzone::eval
