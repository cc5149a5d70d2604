#include "workzone/eval/report.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace workzone::eval {

std::span<const char* const> per_video_columns() {
  static constexpr const char* kColumns[] = {"frame_accuracy",
                                             "event_precision",
                                             "event_recall",
                                             "event_overlap_precision",
                                             "event_overlap_recall",
                                             "transition_precision",
                                             "transition_recall",
                                             "mean_iou",
                                             "macro_f1",
                                             "entry_timing_mae_frames",
                                             "advisory_timing_mae_frames",
                                             "false_activations_per_hour",
                                             "flicker_per_min"};
  return kColumns;
}
namespace fs = std::filesystem;

namespace {

std::string fmt(const std::optional<double>& v, int digits = 4) {
  if (!v) return "–";
  if (*v == std::floor(*v) && std::fabs(*v) < 1e12) return std::to_string(static_cast<long long>(*v));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, *v);
  return buf;
}

std::optional<double> get(const MetricMap& m, const std::string& key) {
  const auto it = m.find(key);
  return it == m.end() ? std::nullopt : it->second;
}

}  // namespace

nlohmann::json metrics_to_json(const MetricMap& metrics) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : metrics) j[k] = v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  return j;
}

nlohmann::json report_to_json(const EvalReport& report, const EvalOptions& options) {
  nlohmann::json j;
  j["options"] = {{"transition_tolerance_frames", options.transition_tolerance_frames},
                  {"min_event_overlap_frames", options.min_event_overlap_frames},
                  {"tolerance_table", options.tolerance_table}};
  nlohmann::json per_video = nlohmann::json::object();
  for (const auto& v : report.videos) {
    per_video[v.video] = v.error ? nlohmann::json{{"error", *v.error}} : metrics_to_json(v.metrics);
  }
  j["per_video"] = std::move(per_video);
  j["summary"] = metrics_to_json(report.summary);
  return j;
}

std::string report_to_markdown(const EvalReport& report, const EvalOptions& options) {
  const MetricMap& s = report.summary;
  std::ostringstream md;
  md << "# Work-zone evaluation\n\n";
  md << "Videos evaluated: " << fmt(get(s, "videos_evaluated")) << " of " << fmt(get(s, "videos_total"))
     << "; transition tolerance ±" << options.transition_tolerance_frames << " frames; minimum event overlap "
     << options.min_event_overlap_frames << " frame(s).\n\n";

  md << "## Transition matching by tolerance\n\n| tolerance ± (frames) | precision | recall | accuracy "
        "|\n|---|---|---|---|\n";
  for (const int tol : options.tolerance_table) {
    const std::string suf = "_tol" + std::to_string(tol);
    md << "| " << tol << " | " << fmt(get(s, "transition_precision" + suf + "_mean")) << " | "
       << fmt(get(s, "transition_recall" + suf + "_mean")) << " | "
       << fmt(get(s, "transition_accuracy" + suf + "_mean")) << " |\n";
  }

  md << "\n## Summary\n\n| metric | mean | std | median | n |\n|---|---|---|---|---|\n";
  for (const auto& [key, value] : s) {
    const std::string suffix = "_mean";
    if (key.size() <= suffix.size() || key.compare(key.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string name = key.substr(0, key.size() - suffix.size());
    if (name.find("_tol") != std::string::npos) continue;  // already in the tolerance table
    md << "| " << name << " | " << fmt(value) << " | " << fmt(get(s, name + "_std")) << " | "
       << fmt(get(s, name + "_median")) << " | " << fmt(get(s, name + "_n")) << " |\n";
  }

  const auto cols = per_video_columns();
  md << "\n## Per video\n\n| video |";
  for (const char* c : cols) md << " " << c << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < cols.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& v : report.videos) {
    md << "| " << v.video << " |";
    if (v.error) {
      md << " " << *v.error;
      for (std::size_t i = 1; i < cols.size(); ++i) md << " |";
      md << " |\n";
      continue;
    }
    for (const char* c : cols) md << " " << fmt(get(v.metrics, c)) << " |";
    md << "\n";
  }
  return md.str();
}

Status write_report(const EvalReport& report, const EvalOptions& options, const std::string& out_dir) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return fail(out_dir + ": cannot create directory (" + ec.message() + ")");
  const std::string json_path = (fs::path(out_dir) / "metrics.json").string();
  std::ofstream j(json_path);
  if (!j) return fail(json_path + ": cannot write");
  j << report_to_json(report, options).dump(2) << "\n";
  const std::string md_path = (fs::path(out_dir) / "metrics.md").string();
  std::ofstream m(md_path);
  if (!m) return fail(md_path + ": cannot write");
  m << report_to_markdown(report, options);
  if (!j || !m) return fail(out_dir + ": write failed");
  return {};
}

}  // namespace workzone::eval
