#include "workzone/context/scene_context_stage.hpp"

#include <algorithm>
#include <map>

namespace workzone {
const std::string& ContextVote::add(const std::string& label) {
  votes_.push_back(label);
  while (votes_.size() > window_) votes_.pop_front();
  std::map<std::string, int> counts;
  for (const auto& v : votes_) ++counts[v];
  int best = 0;
  for (const auto& [l, n] : counts) best = std::max(best, n);
  if (!current_.empty() && counts[current_] == best) return current_;
  // Among the tied labels, the one seen most recently.
  for (auto it = votes_.rbegin(); it != votes_.rend(); ++it) {
    if (counts[*it] == best) {
      current_ = *it;
      break;
    }
  }
  return current_;
}

SceneContextStage::SceneContextStage(std::unique_ptr<SceneClassifier> classifier, SceneContextConfig config,
                                     TemporalConfig base)
    : classifier_(std::move(classifier)),
      config_(std::move(config)),
      base_(std::move(base)),
      vote_(config_.vote_window) {}

TemporalConfig SceneContextStage::parameters_for(const std::string& label) const {
  auto it = config_.presets.find(label);
  return it == config_.presets.end() ? base_ : apply_overrides(base_, it->second);
}

Result<SceneContextStep> SceneContextStage::step(const cv::Mat& frame_bgr) {
  SceneContextStep out;
  const std::int64_t frame = frame_++;
  if (frame % std::max(1, config_.every_n_frames) == 0) {
    auto c = classifier_->classify(frame_bgr);
    if (!c) return tl::unexpected(c.error());
    ++classifications_;
    const std::string before = vote_.current();
    const std::string& now = vote_.add(c->label);
    out.classification = std::move(*c);
    if (now != before) {
      out.changed = true;
      ++changes_;
      const TemporalConfig p = parameters_for(now);
      out.parameters = TemporalParameterChange{p.fusion, p.state_machine};
    }
  }
  out.label = vote_.current();
  return out;
}

Result<SceneContextStep> SceneContextStage::step(const cv::Mat& frame_bgr, TemporalCore& core) {
  auto out = step(frame_bgr);
  if (out && out->parameters) core.set_parameters(out->parameters->fusion, out->parameters->state_machine);
  return out;
}

}  // namespace workzone
