#pragma once
#include <optional>

#include "workzone/temporal/temporal_config.hpp"

namespace workzone {

/// c_fused = c_yolo when no verification score exists or c_yolo <= clip_gate, else the weighted blend.
inline double fuse_scores(double c_yolo, std::optional<double> c_clip, const FusionConfig& config) {
  if (!c_clip || c_yolo <= config.clip_gate) return c_yolo;
  return config.yolo_weight * c_yolo + (1.0 - config.yolo_weight) * *c_clip;
}

/// c_ema(t) = beta * x(t) + (1 - beta) * c_ema(t-1), with c_ema(-1) = 0.
class Ema {
 public:
  explicit Ema(double beta) : beta_(beta) {}
  double update(double x) {
    value_ = beta_ * x + (1.0 - beta_) * value_;
    return value_;
  }
  double value() const { return value_; }
  /// Changes the smoothing from the next update on; the current value is kept.
  void set_beta(double beta) { beta_ = beta; }

 private:
  double beta_;
  double value_ = 0.0;
};

}  // namespace workzone
