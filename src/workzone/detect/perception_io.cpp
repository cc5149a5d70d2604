#include "workzone/detect/perception_io.hpp"

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

namespace workzone {

using nlohmann::json;

Result<FramePerception> parse_perception_line(const std::string& line, const std::string& where) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::parse_error& e) {
    return fail(where + ": malformed JSON: " + e.what());
  }
  if (!j.is_object()) return fail(where + ": expected a JSON object per line");
  FramePerception p;
  try {
    if (!j.contains("frame") || !j["frame"].is_number_integer())
      return fail(where + ": missing integer \"frame\"");
    p.frame = j["frame"].get<std::int64_t>();
    if (p.frame < 0) return fail(where + ": \"frame\" must be >= 0");
    if (!j.contains("time_sec") || !j["time_sec"].is_number())
      return fail(where + ": missing number \"time_sec\"");
    p.time_sec = j["time_sec"].get<double>();
    if (!std::isfinite(p.time_sec)) return fail(where + ": \"time_sec\" must be finite");
    if (j.contains("clip") && !j["clip"].is_null()) {
      if (!j["clip"].is_number()) return fail(where + ": \"clip\" must be a number in [0, 1]");
      const double clip = j["clip"].get<double>();
      if (!(clip >= 0.0 && clip <= 1.0)) return fail(where + ": \"clip\" must be a number in [0, 1]");
      p.clip = clip;
    }
    if (j.contains("detections")) {
      const json& dets = j["detections"];
      if (!dets.is_array()) return fail(where + ": \"detections\" must be an array");
      p.detections.reserve(dets.size());
      for (std::size_t i = 0; i < dets.size(); ++i) {
        const json& d = dets[i];
        const std::string at = where + ": detections[" + std::to_string(i) + "]";
        if (!d.is_object() || !d.contains("class") || !d["class"].is_string())
          return fail(at + " needs a string \"class\"");
        if (!d.contains("score") || !d["score"].is_number()) return fail(at + " needs a number \"score\"");
        const double score = d["score"].get<double>();
        if (!(score >= 0.0 && score <= 1.0)) return fail(at + ": \"score\" must be in [0, 1]");
        Detection det;
        det.class_name = d["class"].get<std::string>();
        det.score = static_cast<float>(score);
        if (d.contains("box")) {
          const json& b = d["box"];
          if (!b.is_array() || b.size() != 4 ||
              !std::all_of(b.begin(), b.end(), [](const json& v) { return v.is_number(); }))
            return fail(at + ": \"box\" must be [x1, y1, x2, y2]");
          const auto x1 = b[0].get<float>(), y1 = b[1].get<float>(), x2 = b[2].get<float>(),
                     y2 = b[3].get<float>();
          det.box = cv::Rect2f(x1, y1, x2 - x1, y2 - y1);
        }
        if (d.contains("coasted")) {
          if (!d["coasted"].is_boolean()) return fail(at + ": \"coasted\" must be true or false");
          det.coasted = d["coasted"].get<bool>();
        }
        p.detections.push_back(std::move(det));
      }
    }
  } catch (const json::exception& e) {
    return fail(where + ": " + e.what());
  }
  return p;
}

std::string format_perception_line(const FramePerception& p) {
  json j;
  j["frame"] = p.frame;
  j["time_sec"] = p.time_sec;
  json dets = json::array();
  for (const Detection& d : p.detections) {
    json det = {{"class", d.class_name},
                {"score", d.score},
                {"box", {d.box.x, d.box.y, d.box.x + d.box.width, d.box.y + d.box.height}}};
    if (d.coasted) det["coasted"] = true;
    dets.push_back(std::move(det));
  }
  j["detections"] = std::move(dets);
  if (p.clip) j["clip"] = *p.clip;
  return j.dump();
}

Result<PerceptionReader> PerceptionReader::open(const std::string& path) {
  PerceptionReader r;
  r.path_ = path;
  if (!std::filesystem::is_regular_file(path)) return fail(path + ": perception file not found");
  r.in_ = std::make_unique<std::ifstream>(path);
  if (!*r.in_) return fail(path + ": cannot open perception file");
  return r;
}

Result<std::optional<FramePerception>> PerceptionReader::next() {
  std::string line;
  while (std::getline(*in_, line)) {
    ++line_number_;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto p = parse_perception_line(line, path_ + ":" + std::to_string(line_number_));
    if (!p) return tl::unexpected(p.error());
    return std::optional<FramePerception>(std::move(*p));
  }
  if (in_->bad()) return fail(path_ + ": read error after line " + std::to_string(line_number_));
  return std::optional<FramePerception>();
}

Result<std::vector<FramePerception>> read_perception_file(const std::string& path) {
  auto reader = PerceptionReader::open(path);
  if (!reader) return tl::unexpected(reader.error());
  std::vector<FramePerception> all;
  while (true) {
    auto next = reader->next();
    if (!next) return tl::unexpected(next.error());
    if (!*next) break;
    all.push_back(std::move(**next));
  }
  return all;
}

Result<PerceptionWriter> PerceptionWriter::create(const std::string& path) {
  PerceptionWriter w;
  w.path_ = path;
  w.out_ = std::make_unique<std::ofstream>(path, std::ios::trunc);
  if (!*w.out_) return fail(path + ": cannot create perception file");
  return w;
}

Status PerceptionWriter::write(const FramePerception& perception) {
  *out_ << format_perception_line(perception) << '\n';
  out_->flush();
  if (!*out_) return fail(path_ + ": write failed");
  return {};
}

}  // namespace workzone
