#pragma once
// Serialises evaluation results: JSON with sorted keys (nlohmann's std::map objects), and a Markdown table.
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "workzone/core/result.hpp"
#include "workzone/eval/metrics.hpp"

namespace workzone::eval {

/// The metrics shown per video in the Markdown and HTML reports, in column order.
std::span<const char* const> per_video_columns();

nlohmann::json metrics_to_json(const MetricMap& metrics);
/// {"options": {...}, "per_video": {video: metrics | {"error": ...}}, "summary": {...}}
nlohmann::json report_to_json(const EvalReport& report, const EvalOptions& options);
/// Summary table (mean, std, median, n per metric), the transition-tolerance table and a per-video table.
std::string report_to_markdown(const EvalReport& report, const EvalOptions& options);

/// Writes metrics.json and metrics.md into `out_dir` (created when missing).
Status write_report(const EvalReport& report, const EvalOptions& options, const std::string& out_dir);

}  // namespace workzone::eval
