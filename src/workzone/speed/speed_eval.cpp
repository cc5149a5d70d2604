#include "workzone/speed/speed_eval.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/core.hpp>

namespace workzone {
namespace {

using nlohmann::json;

double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

struct Counts {
  int signs = 0, read = 0, confirmations = 0, correct = 0;
  json to_json() const {
    return {{"signs", signs},
            {"read", read},
            {"confirmations", confirmations},
            {"correct_confirmations", correct},
            {"precision", confirmations > 0 ? static_cast<double>(correct) / confirmations : 1.0},
            {"recall", signs > 0 ? static_cast<double>(read) / signs : 0.0}};
  }
};

// Frames of legible text a phase needs for its pass to count as readable (tools/speed_table.py uses the
// same).
constexpr int kMinLegiblePhaseFrames = 3;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

Result<json> evaluate_speed(const json& truth, const std::vector<json>& events) {
  if (!truth.contains("signs") || !truth["signs"].is_array()) return fail("speed truth has no 'signs' list");
  const double fps = truth.value("fps", 30.0);
  const auto& signs = truth["signs"];
  // Per sign: frame -> box.
  std::vector<std::map<std::int64_t, cv::Rect2d>> boxes(signs.size());
  for (std::size_t i = 0; i < signs.size(); ++i)
    for (const auto& b : signs[i]["boxes"])
      boxes[i][b[0].get<std::int64_t>()] =
          cv::Rect2d(b[1].get<double>(), b[2].get<double>(), b[3].get<double>(), b[4].get<double>());

  struct Confirmation {
    std::int64_t frame;
    int value;
    std::string cls, source;
    int sign = -1;
  };
  std::vector<Confirmation> confs;
  for (const auto& e : events) {
    if (e.value("type", "") != "speed_sign") continue;
    Confirmation c{e.value("frame", std::int64_t{0}), e.value("value_mph", 0), e.value("class", ""),
                   e.value("source", ""), -1};
    if (e.contains("box") && e["box"].is_array() && e["box"].size() == 4) {
      const cv::Rect2d box(e["box"][0].get<double>(), e["box"][1].get<double>(), e["box"][2].get<double>(),
                           e["box"][3].get<double>());
      double best = 0.1;
      // The box is from box_frame: on a live source a confirmation can come after its sign left the frame.
      const std::int64_t box_frame = e.value("box_frame", c.frame);
      for (std::size_t i = 0; i < signs.size(); ++i) {
        // The event's box is the detection's (jittered, maybe a frame late); look at neighbouring frames too.
        for (std::int64_t df : {0, -1, 1, -2, 2}) {
          auto it = boxes[i].find(box_frame + df);
          if (it == boxes[i].end()) continue;
          const double v = iou(box, it->second);
          if (v > best) best = v, c.sign = static_cast<int>(i);
        }
      }
    }
    confs.push_back(c);
  }

  std::map<std::string, Counts> by_kind;
  Counts all;
  json per_sign = json::array();
  std::map<std::string, std::map<std::string, int>> confusion;  // truth value -> read value -> count
  int wrong = 0, advisory_as_limit = 0, spurious = 0, other_as_limit = 0;
  std::vector<double> latency;
  std::vector<bool> read(signs.size(), false);
  // Message-board passes, and among them those that show both phases while legible: a generated board
  // alternates its phases every 1.5 s, so a pass may show its value only while too small to read, and the
  // law-aware reader rightly says nothing then (field notes D3).
  int board_passes = 0, boards_read = 0, legible_passes = 0, legible_read = 0;
  for (const auto& c : confs) {
    if (c.cls != "regulatory") continue;
    if (c.sign < 0) {
      ++spurious;  // a limit no sign in the truth explains
      ++all.confirmations;
      continue;
    }
    const auto& s = signs[static_cast<std::size_t>(c.sign)];
    if (!s.value("regulatory", false)) {
      ++advisory_as_limit;
      ++all.confirmations;
      continue;
    }
    const std::string kind = s.value("kind", "");
    ++all.confirmations;
    ++by_kind[kind].confirmations;
    if (c.value == s.value("value_mph", 0)) {
      ++all.correct;
      ++by_kind[kind].correct;
    } else {
      ++wrong;
    }
  }
  for (std::size_t i = 0; i < signs.size(); ++i) {
    const auto& s = signs[i];
    const bool regulatory = s.value("regulatory", false);
    const int value = s.value("value_mph", 0);
    const std::string kind = s.value("kind", "");
    json j = {{"id", s.value("id", static_cast<int>(i))},
              {"kind", kind},
              {"value_mph", value},
              {"regulatory", regulatory},
              {"first_legible_frame", s.value("first_legible_frame", -1)}};
    json reads = json::array();
    std::int64_t first_correct = -1;
    for (const auto& c : confs) {
      if (c.sign != static_cast<int>(i)) continue;
      reads.push_back({{"frame", c.frame}, {"class", c.cls}, {"value_mph", c.value}});
      if (c.cls == "regulatory" && c.value == value && first_correct < 0) first_correct = c.frame;
    }
    j["confirmations"] = reads;
    if (regulatory) {
      ++all.signs;
      ++by_kind[kind].signs;
      std::string got = "none";
      for (const auto& c : confs)
        if (c.sign == static_cast<int>(i) && c.cls == "regulatory") {
          got = std::to_string(c.value);
          if (c.value == value) break;
        }
      ++confusion[std::to_string(value)][got];
      if (first_correct >= 0) {
        read[i] = true;
        ++all.read;
        ++by_kind[kind].read;
        const std::int64_t legible = s.value("first_legible_frame", std::int64_t{-1});
        if (legible >= 0) {
          const double dt = static_cast<double>(first_correct - legible) / fps;
          latency.push_back(dt);
          j["seconds_to_confirm"] = std::round(dt * 1000.0) / 1000.0;
        }
      }
      j["read"] = first_correct >= 0;
      if (s.contains("legible_phase_frames") && s["legible_phase_frames"].is_array()) {
        ++board_passes;
        boards_read += first_correct >= 0;
        const auto& phases = s["legible_phase_frames"];
        const bool both = !phases.empty() && std::all_of(phases.begin(), phases.end(), [](const json& n) {
          return n.is_number() && n.get<int>() >= kMinLegiblePhaseFrames;
        });
        legible_passes += both;
        legible_read += both && first_correct >= 0;
      }
    }
    per_sign.push_back(std::move(j));
  }
  (void)other_as_limit;
  json kinds = json::object();
  for (const auto& [k, v] : by_kind) kinds[k] = v.to_json();
  json result = all.to_json();
  result["by_kind"] = kinds;
  result["wrong_value"] = wrong;
  result["advisory_as_limit"] = advisory_as_limit;
  result["unmatched_limits"] = spurious;
  result["confusion"] = confusion;
  result["seconds_to_confirm"] = {
      {"median", median(latency)},
      {"max", latency.empty() ? 0.0 : *std::max_element(latency.begin(), latency.end())},
      {"n", latency.size()}};
  result["board_passes"] = {{"passes", board_passes},
                            {"read", boards_read},
                            {"both_phases_legible", legible_passes},
                            {"both_phases_legible_read", legible_read},
                            {"min_phase_frames", kMinLegiblePhaseFrames}};
  result["signs_detail"] = per_sign;
  return result;
}

Result<json> evaluate_speed_files(const std::string& truth_path, const std::string& run_dir) {
  std::ifstream t(truth_path);
  if (!t) return fail(truth_path + ": cannot read speed truth");
  json truth;
  try {
    t >> truth;
  } catch (const json::exception& e) {
    return fail(truth_path + ": malformed JSON: " + e.what());
  }
  const std::string events_path = (std::filesystem::path(run_dir) / "events.jsonl").string();
  std::ifstream in(events_path);
  if (!in) return fail(events_path + ": cannot read run events");
  std::vector<json> events;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    try {
      events.push_back(json::parse(line));
    } catch (const json::exception& e) {
      return fail(events_path + ":" + std::to_string(n) + ": malformed JSON: " + e.what());
    }
  }
  return evaluate_speed(truth, events);
}

std::string speed_eval_markdown(const json& r) {
  std::ostringstream md;
  const auto pct = [](double v) {
    std::ostringstream s;
    s.precision(3);
    s << v;
    return s.str();
  };
  md << "# Speed-limit reading\n\n";
  md << "| scope | signs | read | confirmations | correct | precision | recall "
        "|\n|---|---|---|---|---|---|---|\n";
  const auto row = [&](const std::string& name, const json& c) {
    md << "| " << name << " | " << c["signs"] << " | " << c["read"] << " | " << c["confirmations"] << " | "
       << c["correct_confirmations"] << " | " << pct(c["precision"].get<double>()) << " | "
       << pct(c["recall"].get<double>()) << " |\n";
  };
  row("all", r);
  for (const auto& [k, v] : r["by_kind"].items()) row(k, v);
  md << "\n- wrong regulatory values: " << r["wrong_value"] << "\n";
  md << "- advisory plaques reported as limits: " << r["advisory_as_limit"] << "\n";
  md << "- limits matching no sign: " << r["unmatched_limits"] << "\n";
  md << "- time from first legible frame to confirmation: median "
     << pct(r["seconds_to_confirm"]["median"].get<double>()) << " s, max "
     << pct(r["seconds_to_confirm"]["max"].get<double>()) << " s (n = " << r["seconds_to_confirm"]["n"]
     << ")\n";
  if (r.contains("board_passes") && r["board_passes"]["passes"].get<int>() > 0) {
    const auto& b = r["board_passes"];
    md << "- message-board passes read: " << b["read"] << "/" << b["passes"]
       << " (of those showing both phases for >= " << b["min_phase_frames"]
       << " legible frames: " << b["both_phases_legible_read"] << "/" << b["both_phases_legible"] << ")\n";
  }
  md << "\n## Confusion (truth -> confirmed)\n\n| truth | confirmed | count |\n|---|---|---|\n";
  for (const auto& [t, m] : r["confusion"].items())
    for (const auto& [g, n] : m.items()) md << "| " << t << " | " << g << " | " << n << " |\n";
  return md.str();
}

}  // namespace workzone
