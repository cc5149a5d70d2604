#pragma once
#include <string>
#include <unordered_map>
#include <vector>

#include "workzone/core/types.hpp"
#include "workzone/temporal/temporal_config.hpp"

namespace workzone {

/// c_yolo(t) = (1/|G|) * sum over groups g of the max score of the detections in g (0 for an empty group).
class CueScorer {
 public:
  explicit CueScorer(CueGroupsConfig config);

  double score(const std::vector<Detection>& detections) const;
  /// Best score per group, in config order (for diagnostics and the overlay).
  std::vector<double> group_maxima(const std::vector<Detection>& detections) const;
  /// Index of the group a class belongs to, or -1 when it belongs to none.
  int group_of(const std::string& class_name) const;
  const CueGroupsConfig& config() const { return config_; }

 private:
  CueGroupsConfig config_;
  std::unordered_map<std::string, int> exact_;
  std::vector<std::pair<std::string, int>> prefixes_;
  mutable std::unordered_map<std::string, int> cache_;  // resolved names, prefix matches included
};

}  // namespace workzone
