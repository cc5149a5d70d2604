#pragma once
// Scores speed-limit reading of a run against the synthetic drive's speed_truth.json: per-sign precision
// and recall as in the paper (a sign is read when the limit confirmed from it equals its value), the value
// confusion matrix, wrong values, advisory plaques reported as limits, and time to confirmation.
#include <string>

#include <nlohmann/json.hpp>

#include "workzone/core/result.hpp"

namespace workzone {

/// `truth` is speed_truth.json; `events` the run's events.jsonl lines (only "speed_sign" events are used).
/// A confirmation belongs to the truth sign whose box on that frame overlaps its box best (IoU >= 0.1).
Result<nlohmann::json> evaluate_speed(const nlohmann::json& truth, const std::vector<nlohmann::json>& events);

/// Reads speed_truth.json and RUN_DIR/events.jsonl and scores them.
Result<nlohmann::json> evaluate_speed_files(const std::string& truth_path, const std::string& run_dir);

/// Markdown rendering of evaluate_speed's result.
std::string speed_eval_markdown(const nlohmann::json& result);

}  // namespace workzone
