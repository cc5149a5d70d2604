#include "workzone/temporal/cue_score.hpp"

#include <algorithm>

namespace workzone {

CueScorer::CueScorer(CueGroupsConfig config, CueScoringConfig scoring)
    : config_(std::move(config)), crowd_gain_(scoring.crowd_gain) {
  for (int g = 0; g < static_cast<int>(config_.groups.size()); ++g) {
    double weight = 1.0;
    for (const auto& [name, w] : scoring.group_weights) {
      if (name == config_.groups[g].first) weight = w;
    }
    weights_.push_back(weight);
    weight_sum_ += weight;
    for (const std::string& name : config_.groups[g].second) {
      if (!name.empty() && name.back() == '*') {
        prefixes_.emplace_back(name.substr(0, name.size() - 1), g);
      } else {
        exact_.emplace(name, g);  // the first group that lists a class owns it
      }
    }
  }
}

int CueScorer::group_of(const std::string& class_name) const {
  if (auto it = cache_.find(class_name); it != cache_.end()) return it->second;
  int group = -1;
  if (auto it = exact_.find(class_name); it != exact_.end()) {
    group = it->second;
  } else {
    for (const auto& [prefix, g] : prefixes_) {
      if (class_name.compare(0, prefix.size(), prefix) == 0) {
        group = g;
        break;
      }
    }
  }
  cache_.emplace(class_name, group);
  return group;
}

std::vector<double> CueScorer::group_maxima(const std::vector<Detection>& detections) const {
  std::vector<double> maxima(config_.groups.size(), 0.0);
  for (const Detection& d : detections) {
    const int g = group_of(d.class_name);
    if (g >= 0) maxima[g] = std::max(maxima[g], static_cast<double>(d.score));
  }
  return maxima;
}

double CueScorer::score(const std::vector<Detection>& detections) const {
  if (config_.groups.empty() || weight_sum_ <= 0.0) return 0.0;
  const std::size_t n = config_.groups.size();
  std::vector<double> maxima(n, 0.0);
  std::vector<double> sums(n, 0.0);
  for (const Detection& d : detections) {
    const int g = group_of(d.class_name);
    if (g < 0) continue;
    maxima[g] = std::max(maxima[g], static_cast<double>(d.score));
    sums[g] += d.score;
  }
  double total = 0.0;
  for (std::size_t g = 0; g < n; ++g) {
    const double term = std::min(1.0, maxima[g] + crowd_gain_ * (sums[g] - maxima[g]));
    total += weights_[g] * term;
  }
  return total / weight_sum_;
}

}  // namespace workzone
