#pragma once
// The overlay video: detections, a state banner and a scrolling confidence plot (c_yolo and c_ema with the
// hysteresis thresholds), like the paper's confidence figure.
#include <deque>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "workzone/core/result.hpp"
#include "workzone/output/timeline_writer.hpp"
#include "workzone/temporal/temporal_core.hpp"

namespace workzone {

struct OverlayConfig {
  double plot_window_s = 10.0;  // seconds of history in the scrolling plot
  int plot_height = 110;        // pixels
};

class OverlayRenderer {
 public:
  OverlayRenderer(OverlayConfig config, StateMachineConfig thresholds, const CueScorer& scorer)
      : config_(config), thresholds_(thresholds), scorer_(scorer) {}
  /// Draws onto a copy of `frame`.
  cv::Mat render(const cv::Mat& frame, const std::vector<Detection>& detections, const TemporalOutput& row,
                 const SpeedColumns& speed);

 private:
  void draw_plot(cv::Mat& canvas, double now);

  OverlayConfig config_;
  StateMachineConfig thresholds_;
  const CueScorer& scorer_;
  struct Sample {
    double t, c_yolo, c_ema;
  };
  std::deque<Sample> history_;
};

/// An mp4 writer that opens lazily on the first frame (size known then) and reports failures as errors.
class OverlayVideoWriter {
 public:
  OverlayVideoWriter(std::string path, double fps) : path_(std::move(path)), fps_(fps > 0 ? fps : 30.0) {}
  Status write(const cv::Mat& frame);

 private:
  std::string path_;
  double fps_;
  cv::VideoWriter writer_;
};

}  // namespace workzone
