#include "workzone/eval/html_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "workzone/eval/report.hpp"

namespace workzone::eval {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Overlay videos up to this size are inlined (base64 adds a third); H.264 at the overlay's quality is
// about 0.5 MB per minute of 960x540 video.
constexpr std::uintmax_t kMaxInlineVideoBytes = 48ULL << 20;

std::string escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string cell(const json& v) {
  if (v.is_null()) return "–";
  if (v.is_number()) {
    const double d = v.get<double>();
    if (d == std::floor(d) && std::fabs(d) < 1e12) return std::to_string(static_cast<long long>(d));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", d);
    return buf;
  }
  if (v.is_string()) return escape(v.get<std::string>());
  return escape(v.dump());
}

Result<json> read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return fail(p.string() + ": cannot open");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    return fail(p.string() + ": invalid JSON (" + e.what() + ")");
  }
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const char* kHeadlineMetrics[] = {"frame_accuracy",
                                  "event_precision",
                                  "event_recall",
                                  "event_f1",
                                  "event_overlap_precision",
                                  "event_overlap_recall",
                                  "event_overlap_f1",
                                  "transition_precision",
                                  "transition_recall",
                                  "transition_accuracy",
                                  "iou_outside",
                                  "iou_approaching",
                                  "iou_inside",
                                  "iou_exiting",
                                  "mean_iou",
                                  "macro_precision",
                                  "macro_recall",
                                  "macro_f1",
                                  "entry_timing_mae_frames",
                                  "entry_timing_mae_sec",
                                  "advisory_timing_mae_frames",
                                  "advisory_timing_mae_sec",
                                  "lead_time_sec",
                                  "false_activations_per_hour",
                                  "flicker_per_min",
                                  "advisory_coverage_ratio"};

void metrics_section(std::ostringstream& h, const json& m) {
  const json& s = m["summary"];
  h << "<h2>Evaluation</h2><p>Videos evaluated: " << cell(s.value("videos_evaluated", json())) << " of "
    << cell(s.value("videos_total", json())) << ".</p>";
  h << "<h3>Transition matching by tolerance</h3><table><tr><th>tolerance ± (frames)</th><th>precision</th>"
       "<th>recall</th><th>accuracy</th></tr>";
  std::vector<int> tols = {0, 5, 15, 30};
  if (m.contains("options") && m["options"].contains("tolerance_table")) {
    tols = m["options"]["tolerance_table"].get<std::vector<int>>();
  }
  for (const int t : tols) {
    const std::string suf = "_tol" + std::to_string(t) + "_mean";
    h << "<tr><td>" << t << "</td><td>" << cell(s.value("transition_precision" + suf, json())) << "</td><td>"
      << cell(s.value("transition_recall" + suf, json())) << "</td><td>"
      << cell(s.value("transition_accuracy" + suf, json())) << "</td></tr>";
  }
  h << "</table><h3>Summary</h3><table><tr><th>metric</th><th>mean</th><th>std</th><th>median</th><th>n</"
       "th></tr>";
  for (const char* k : kHeadlineMetrics) {
    const std::string key = k;
    if (!s.contains(key + "_mean")) continue;
    h << "<tr><td>" << key << "</td><td>" << cell(s[key + "_mean"]) << "</td><td>" << cell(s[key + "_std"])
      << "</td><td>" << cell(s.value(key + "_median", json())) << "</td><td>" << cell(s[key + "_n"])
      << "</td></tr>";
  }
  h << "</table><h3>Per video</h3><div class=scroll><table><tr><th>video</th>";
  const auto cols = per_video_columns();
  for (const char* c : cols) h << "<th>" << c << "</th>";
  h << "</tr>";
  for (const auto& [video, v] : m["per_video"].items()) {
    h << "<tr><td>" << escape(video) << "</td>";
    if (v.contains("error")) {
      h << "<td style=\"text-align:left\" colspan=" << cols.size() << ">" << cell(v["error"]) << "</td></tr>";
      continue;
    }
    for (const char* c : cols) h << "<td>" << cell(v.value(c, json())) << "</td>";
    h << "</tr>";
  }
  h << "</table></div>";
}

void object_table(std::ostringstream& h, const std::string& title, const json& rows) {
  if (!rows.is_array() || rows.empty()) return;
  h << "<h2>" << escape(title) << "</h2><table><tr>";
  std::vector<std::string> keys;
  for (const auto& [k, v] : rows[0].items()) keys.push_back(k);
  for (const auto& k : keys) h << "<th>" << escape(k) << "</th>";
  h << "</tr>";
  for (const auto& r : rows) {
    h << "<tr>";
    for (const auto& k : keys) h << "<td>" << cell(r.value(k, json())) << "</td>";
    h << "</tr>";
  }
  h << "</table>";
}

}  // namespace

std::string base64_encode(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const auto n = (static_cast<unsigned char>(bytes[i]) << 16) |
                   (static_cast<unsigned char>(bytes[i + 1]) << 8) | static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += kAlphabet[(n >> 6) & 63];
    out += kAlphabet[n & 63];
  }
  if (i < bytes.size()) {
    const unsigned n = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0U);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

Result<std::string> build_html_report(const std::string& run_dir) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) return fail(run_dir + ": not a directory");
  std::ostringstream h;
  h << "<!DOCTYPE html><html><head><meta charset=utf-8><title>workzone report</title><style>"
       "body{font-family:sans-serif;margin:24px;color:#222}table{border-collapse:collapse;margin:8px 0 16px}"
       "td,th{border:1px solid #ccc;padding:3px 8px;font-size:13px;text-align:right}th{background:#f0f0f0}"
       "td:first-child{text-align:left}.scroll{max-height:480px;overflow:auto}img{max-width:100%;"
       "border:1px solid #ddd;margin:4px 0}.thumbs img{width:240px;margin:4px}figure{margin:0 0 12px}"
       "figcaption{font-size:12px;color:#555}</style></head><body>";
  h << "<h1>workzone report</h1><p>" << escape(fs::absolute(run_dir).string()) << "</p>";
  bool any = false;
  if (fs::exists(fs::path(run_dir) / "metrics.json")) {
    auto m = read_json(fs::path(run_dir) / "metrics.json");
    if (!m) return tl::unexpected(m.error());
    if (!m->contains("summary") || !m->contains("per_video")) {
      return fail((fs::path(run_dir) / "metrics.json").string() + ": not a `workzone eval` metrics file");
    }
    metrics_section(h, *m);
    any = true;
  }
  for (const char* name : {"calibration.json", "ablation.json"}) {
    const fs::path p = fs::path(run_dir) / name;
    if (!fs::exists(p)) continue;
    auto j = read_json(p);
    if (!j) return tl::unexpected(j.error());
    if (name == std::string("ablation.json")) {
      if (j->contains("rows")) object_table(h, "Ablation", (*j)["rows"]);
    } else {
      // Every candidate is in calibration.json; the page shows the outcome, the Pareto plot the trade-off.
      if (j->contains("summary")) object_table(h, "Calibration", json::array({(*j)["summary"]}));
      if (j->contains("best")) object_table(h, "Calibrated parameters", json::array({(*j)["best"]}));
    }
    any = true;
  }
  std::vector<fs::path> plots;
  std::vector<fs::path> thumbs;
  std::vector<fs::path> videos;
  for (auto it = fs::recursive_directory_iterator(run_dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    if (it->path().filename() == "overlay.mp4") videos.push_back(it->path());
    std::string ext = it->path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext != ".png" && ext != ".jpg" && ext != ".jpeg") continue;
    (ext == ".png" && it->path().parent_path().filename() != "thumbnails" ? plots : thumbs)
        .push_back(it->path());
  }
  std::sort(plots.begin(), plots.end());
  std::sort(thumbs.begin(), thumbs.end());
  // Summary figures before the per-video ones.
  std::stable_partition(plots.begin(), plots.end(), [](const fs::path& p) {
    const std::string s = p.stem().string();
    return s == "transition_tolerance" || s == "pareto";
  });
  std::sort(videos.begin(), videos.end());
  if (!videos.empty()) h << "<h2>Overlay videos</h2>";
  for (const auto& p : videos) {
    // Inlined while the page stays a reasonable size; a larger video is linked (relative to RUN_DIR, where
    // the page is written by default).
    const std::string rel = fs::relative(p, run_dir).string();
    h << "<figure><video controls muted playsinline preload=metadata style=\"max-width:100%\" src=\"";
    if (fs::file_size(p, ec) <= kMaxInlineVideoBytes && !ec)
      h << "data:video/mp4;base64," << base64_encode(read_bytes(p));
    else
      h << escape(rel);
    h << "\"></video><figcaption>" << escape(rel) << "</figcaption></figure>";
  }
  if (!plots.empty()) h << "<h2>Plots</h2>";
  for (const auto& p : plots) {
    h << "<figure><img alt=\"" << escape(p.filename().string()) << "\" src=\"data:image/png;base64,"
      << base64_encode(read_bytes(p)) << "\"><figcaption>" << escape(fs::relative(p, run_dir).string())
      << "</figcaption></figure>";
  }
  if (!thumbs.empty()) {
    h << "<h2>Frames</h2><div class=thumbs>";
    for (const auto& p : thumbs) {
      const std::string mime = p.extension() == ".png" ? "image/png" : "image/jpeg";
      h << "<img title=\"" << escape(fs::relative(p, run_dir).string()) << "\" src=\"data:" << mime
        << ";base64," << base64_encode(read_bytes(p)) << "\">";
    }
    h << "</div>";
  }
  if (!any && plots.empty() && thumbs.empty() && videos.empty()) {
    return fail(
        run_dir +
        ": nothing to report (no metrics.json, calibration.json, ablation.json, images or overlay.mp4)");
  }
  h << "</body></html>\n";
  return h.str();
}

}  // namespace workzone::eval
