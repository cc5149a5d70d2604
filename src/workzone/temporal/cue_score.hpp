#pragma once
#include <string>
#include <unordered_map>
#include <vector>

#include "workzone/core/types.hpp"
#include "workzone/temporal/temporal_config.hpp"

namespace workzone {

/// c_yolo(t) = sum_g w_g * term_g / sum_g w_g, term_g = min(1, max_g + crowd_gain * (sum_g - max_g)) over
/// the scores of the detections in group g (0 for an empty group). With the default scoring (all w_g = 1,
/// crowd_gain 0) this is the paper's mean over groups of the best score in each group.
class CueScorer {
 public:
  explicit CueScorer(CueGroupsConfig config, CueScoringConfig scoring = {});

  double score(const std::vector<Detection>& detections) const;
  /// Best score per group, in config order (for diagnostics and the overlay).
  std::vector<double> group_maxima(const std::vector<Detection>& detections) const;
  /// Index of the group a class belongs to, or -1 when it belongs to none.
  int group_of(const std::string& class_name) const;
  const CueGroupsConfig& config() const { return config_; }

 private:
  CueGroupsConfig config_;
  std::vector<double> weights_;  // per group, in config order
  double weight_sum_ = 0.0;
  double crowd_gain_ = 0.0;
  std::unordered_map<std::string, int> exact_;
  std::vector<std::pair<std::string, int>> prefixes_;
  mutable std::unordered_map<std::string, int> cache_;  // resolved names, prefix matches included
};

}  // namespace workzone
