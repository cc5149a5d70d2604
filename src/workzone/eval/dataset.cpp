#include "workzone/eval/dataset.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace workzone::eval {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

Result<std::string> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(path + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trim(const std::string& s) {
  std::size_t b = 0;
  std::size_t e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

// nlohmann's DOM keeps no positions; the first occurrence of the quoted key is where a reader looks.
std::string where_key(const std::string& text, const std::string& source, const std::string& key) {
  const std::size_t at = text.find(json(key).dump());
  if (at == std::string::npos) return source;
  return source + ":" + std::to_string(line_of_offset(text, at));
}

Result<json> parse_json(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    const std::size_t byte = e.byte > 0 ? e.byte - 1 : 0;
    return fail(source + ":" + std::to_string(line_of_offset(text, byte)) + ": invalid JSON (" + e.what() +
                ")");
  }
}

Result<std::int64_t> frame_number(const json& v, const std::string& where) {
  if (v.is_number_integer()) return v.get<std::int64_t>();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d)) return static_cast<std::int64_t>(d);
  }
  return fail(where + ": frame numbers must be integers, got " + v.dump());
}

// Reference normalisation: null lists are skipped, pairs swapped when start > end, then sorted.
Result<StateIntervals> parse_state_map(const json& value, const std::string& where) {
  if (!value.is_object()) return fail(where + ": expected an object {state: [[start, end], ...]}");
  StateIntervals out;
  for (const auto& [state, list] : value.items()) {
    if (list.is_null()) continue;
    if (!list.is_array()) return fail(where + ": state '" + state + "' must be a list of [start, end] pairs");
    std::vector<Interval> intervals;
    for (const auto& pair : list) {
      if (!pair.is_array() || pair.size() != 2) {
        return fail(where + ": state '" + state + "' has " + pair.dump() + ", expected [start, end]");
      }
      auto a = frame_number(pair[0], where + ": state '" + state + "'");
      if (!a) return tl::unexpected(a.error());
      auto b = frame_number(pair[1], where + ": state '" + state + "'");
      if (!b) return tl::unexpected(b.error());
      if (*a < 0 || *b < 0)
        return fail(where + ": state '" + state + "' has a negative frame in " + pair.dump());
      intervals.push_back(Interval{std::min(*a, *b), std::max(*a, *b)});
    }
    std::sort(intervals.begin(), intervals.end(), [](const Interval& x, const Interval& y) {
      return x.start != y.start ? x.start < y.start : x.end < y.end;
    });
    out[state] = std::move(intervals);
  }
  return out;
}

// Minimal RFC 4180 field splitter: quoted fields may hold commas and doubled quotes (ocr_text does).
Result<std::vector<std::string>> split_csv(const std::string& line, const std::string& where) {
  std::vector<std::string> fields;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (quoted) return fail(where + ": unterminated quoted field");
  fields.push_back(cur);
  return fields;
}

std::optional<double> parse_double(const std::string& text) {
  const std::string t = trim(text);
  if (t.empty()) return std::nullopt;
  try {
    std::size_t used = 0;
    const double v = std::stod(t, &used);
    if (used != t.size() || !std::isfinite(v)) return std::nullopt;
    return v;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::int64_t line_of_offset(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n');
}

std::string normalise_state_label(const std::string& label) {
  std::string s = lower(trim(label));
  if (s == "out") return "outside";
  if (s == "approach") return "approaching";
  if (s == "in") return "inside";
  if (s == "exit") return "exiting";
  return s;
}

Result<GroundTruth> parse_ground_truth(const std::string& text, const std::string& source_name) {
  auto doc = parse_json(text, source_name);
  if (!doc) return tl::unexpected(doc.error());
  if (!doc->is_object())
    return fail(source_name + ":1: annotations must be a JSON object keyed by video file name");
  GroundTruth gt;
  for (const auto& [video, value] : doc->items()) {
    auto states = parse_state_map(value, where_key(text, source_name, video) + ": video '" + video + "'");
    if (!states) return tl::unexpected(states.error());
    gt[video] = std::move(*states);
  }
  return gt;
}

Result<GroundTruth> read_ground_truth(const std::string& path) {
  auto text = slurp(path);
  if (!text) return tl::unexpected(text.error());
  return parse_ground_truth(*text, path);
}

VideoPrediction prediction_from_samples(const std::vector<std::int64_t>& frames,
                                        const std::vector<std::string>& labels, std::optional<double> fps) {
  VideoPrediction pred;
  pred.fps = fps;
  std::vector<std::size_t> order(frames.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return frames[a] < frames[b]; });
  // Sample-and-hold: row k's label covers [its frame, next row's frame - 1]; the first row also covers
  // the frames before it, down to 0. Runs of equal labels become one interval.
  std::string run_label;
  std::int64_t run_start = 0;
  bool open = false;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    const std::int64_t from = k == 0 ? 0 : frames[i];
    const std::int64_t to = k + 1 < order.size() ? frames[order[k + 1]] - 1 : frames[i];
    if (to < from) continue;  // a duplicate frame: the later row of equal frames wins
    const std::string& label = labels[i];
    if (open && label == run_label) continue;
    if (open) pred.states[run_label].push_back(Interval{run_start, from - 1});
    run_label = label;
    run_start = from;
    open = true;
  }
  if (open) pred.states[run_label].push_back(Interval{run_start, frames[order.back()]});
  return pred;
}

Result<VideoPrediction> parse_timeline_csv(const std::string& text, const std::string& source_name) {
  std::istringstream in(text);
  std::string line;
  std::int64_t line_no = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    auto fields = split_csv(line, source_name + ":" + std::to_string(line_no));
    if (!fields) return tl::unexpected(fields.error());
    for (auto& f : *fields) header.push_back(lower(trim(f)));
    break;
  }
  if (header.empty()) return fail(source_name + ": empty timeline (no header row)");
  auto column = [&](const char* name) -> int {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int frame_col = column("frame");
  const int state_col = column("state");
  const int time_col = column("time_sec");
  const int yolo_col = column("c_yolo") >= 0 ? column("c_yolo") : column("yolo_score");
  const int ema_col = column("c_ema") >= 0 ? column("c_ema") : column("fused_score_ema");
  if (frame_col < 0 || state_col < 0) {
    return fail(source_name + ":" + std::to_string(line_no) + ": header needs 'frame' and 'state' columns");
  }
  std::vector<std::int64_t> frames;
  std::vector<std::string> labels;
  std::vector<std::optional<double>> times;
  std::vector<std::optional<double>> yolo;
  std::vector<std::optional<double>> ema;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    const std::string where = source_name + ":" + std::to_string(line_no);
    auto fields = split_csv(line, where);
    if (!fields) return tl::unexpected(fields.error());
    const auto& f = *fields;
    const auto need = static_cast<std::size_t>(std::max(frame_col, state_col)) + 1;
    if (f.size() < need) {
      return fail(where + ": " + std::to_string(f.size()) + " fields, expected " +
                  std::to_string(header.size()));
    }
    const auto frame = parse_double(f[static_cast<std::size_t>(frame_col)]);
    if (!frame || *frame < 0 || *frame != std::floor(*frame)) {
      return fail(where + ": frame '" + f[static_cast<std::size_t>(frame_col)] +
                  "' is not a non-negative integer");
    }
    const std::string label = normalise_state_label(f[static_cast<std::size_t>(state_col)]);
    if (label.empty()) return fail(where + ": empty state");
    std::optional<double> t;
    if (time_col >= 0 && static_cast<std::size_t>(time_col) < f.size()) {
      const std::string& cell = f[static_cast<std::size_t>(time_col)];
      t = parse_double(cell);
      if (!t && !trim(cell).empty()) return fail(where + ": time_sec '" + cell + "' is not a number");
    }
    auto curve = [&](int col) -> std::optional<double> {
      if (col < 0 || static_cast<std::size_t>(col) >= f.size()) return std::nullopt;
      return parse_double(f[static_cast<std::size_t>(col)]);
    };
    frames.push_back(static_cast<std::int64_t>(*frame));
    labels.push_back(label);
    times.push_back(t);
    yolo.push_back(curve(yolo_col));
    ema.push_back(curve(ema_col));
  }
  if (frames.empty()) return fail(source_name + ": timeline has a header but no rows");

  std::vector<std::size_t> order(frames.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return frames[a] < frames[b]; });
  std::optional<double> fps;
  if (time_col >= 0) {
    // Pairs with no time advance are skipped: the reference would divide by zero on them.
    std::vector<double> rates;
    for (std::size_t k = 1; k < order.size(); ++k) {
      const auto& t0 = times[order[k - 1]];
      const auto& t1 = times[order[k]];
      if (!t0 || !t1) continue;
      const double dt = *t1 - *t0;
      const double df = static_cast<double>(frames[order[k]] - frames[order[k - 1]]);
      if (dt <= 0.0 || df <= 0.0) continue;
      rates.push_back(df / dt);
    }
    if (!rates.empty()) fps = median_of(rates);
  }
  VideoPrediction pred = prediction_from_samples(frames, labels, fps);
  pred.source = source_name;
  const bool has_yolo = std::any_of(yolo.begin(), yolo.end(), [](const auto& v) { return v.has_value(); });
  const bool has_ema = std::any_of(ema.begin(), ema.end(), [](const auto& v) { return v.has_value(); });
  if (has_yolo || has_ema) {
    for (const std::size_t i : order) {
      pred.curves.frame.push_back(frames[i]);
      if (has_yolo) pred.curves.c_yolo.push_back(yolo[i].value_or(std::nan("")));
      if (has_ema) pred.curves.c_ema.push_back(ema[i].value_or(std::nan("")));
    }
  }
  return pred;
}

Result<VideoPrediction> read_timeline_csv(const std::string& path) {
  auto text = slurp(path);
  if (!text) return tl::unexpected(text.error());
  return parse_timeline_csv(*text, path);
}

std::string video_key_for_timeline(const std::string& path) {
  const fs::path p(path);
  std::string stem = p.stem().string();
  if (stem == "timeline" && p.has_parent_path() && !p.parent_path().filename().empty()) {
    return p.parent_path().filename().string() + ".mp4";
  }
  if (stem.rfind("sota_", 0) == 0) stem = stem.substr(5);
  for (const char* suffix : {"_timeline_fusion", "_timeline", "_calibrated"}) {
    if (ends_with(stem, suffix)) {
      stem = stem.substr(0, stem.size() - std::string(suffix).size());
      break;
    }
  }
  return stem + ".mp4";
}

Result<Predictions> parse_prediction_json(const std::string& text, const std::string& source_name) {
  auto doc = parse_json(text, source_name);
  if (!doc) return tl::unexpected(doc.error());
  if (!doc->is_object())
    return fail(source_name + ":1: predictions must be a JSON object keyed by video file name");
  Predictions preds;
  for (const auto& [video, value] : doc->items()) {
    const std::string where = where_key(text, source_name, video) + ": video '" + video + "'";
    if (!value.is_object()) return fail(where + ": expected {fps, states: {...}}");
    VideoPrediction pred;
    pred.source = source_name;
    if (value.contains("fps") && !value["fps"].is_null()) {
      if (!value["fps"].is_number()) return fail(where + ": fps must be a number or null");
      pred.fps = value["fps"].get<double>();
    }
    // A video without states stays absent, which the report calls "missing predictions or states".
    if (!value.contains("states") || value["states"].is_null()) continue;
    auto states = parse_state_map(value["states"], where);
    if (!states) return tl::unexpected(states.error());
    for (auto& [state, list] : *states) {
      auto& merged = pred.states[normalise_state_label(state)];
      merged.insert(merged.end(), list.begin(), list.end());
      std::sort(merged.begin(), merged.end(), [](const Interval& x, const Interval& y) {
        return x.start != y.start ? x.start < y.start : x.end < y.end;
      });
    }
    preds[video] = std::move(pred);
  }
  return preds;
}

Result<Predictions> read_predictions(const std::string& path, const PredictionReadOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return fail(path + ": no such file or directory");
  if (!fs::is_directory(path, ec)) {
    auto text = slurp(path);
    if (!text) return tl::unexpected(text.error());
    if (lower(fs::path(path).extension().string()) == ".json") return parse_prediction_json(*text, path);
    auto pred = parse_timeline_csv(*text, path);
    if (!pred) return tl::unexpected(pred.error());
    Predictions out;
    out[video_key_for_timeline(path)] = std::move(*pred);
    return out;
  }
  std::vector<std::string> timeline_like;
  std::vector<std::string> sota;
  std::vector<std::string> other_csv;
  for (auto it = fs::recursive_directory_iterator(path, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    const std::string name = it->path().filename().string();
    if (lower(it->path().extension().string()) != ".csv") continue;
    const std::string stem = it->path().stem().string();
    if (stem.find("_timeline") != std::string::npos || stem == "timeline") {
      timeline_like.push_back(it->path().string());
    } else if (stem.rfind("sota_", 0) == 0) {
      sota.push_back(it->path().string());
    } else {
      other_csv.push_back(it->path().string());
    }
  }
  if (ec) return fail(path + ": cannot list directory (" + ec.message() + ")");
  std::vector<std::string> files = timeline_like;
  if (options.reference_file_selection) {
    if (files.empty()) {
      files = sota;
      files.insert(files.end(), other_csv.begin(), other_csv.end());
    }
  } else {
    files.insert(files.end(), sota.begin(), sota.end());
    if (files.empty()) files = other_csv;
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) return fail(path + ": no timeline CSV files found");
  Predictions out;
  std::map<std::string, std::string> origin;
  for (const auto& file : files) {
    auto pred = read_timeline_csv(file);
    if (!pred) return tl::unexpected(pred.error());
    const std::string key = video_key_for_timeline(file);
    if (origin.count(key) != 0U) {
      return fail(file + ": video key '" + key + "' was already read from " + origin[key]);
    }
    origin[key] = file;
    out[key] = std::move(*pred);
  }
  return out;
}

}  // namespace workzone::eval
