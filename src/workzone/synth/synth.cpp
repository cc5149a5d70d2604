#include "workzone/synth/synth.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "workzone/detect/perception_io.hpp"

namespace workzone::synth {
namespace {

using nlohmann::json;

cv::Rect2d clip_to_frame(const cv::Rect2d& box, const Camera& camera) {
  return box & cv::Rect2d(0.0, 0.0, camera.width, camera.height);
}

double camera_z_at(const Scenario& s, double t) { return s.config.speed_mps * t; }

const char* const kTraceClasses[] = {
    "Cone",        "Drum",         "Barricade", "Vertical Panel", "Temporary Traffic Control Sign",
    "Arrow Board", "Work Vehicle", "Worker"};

}  // namespace

std::int64_t frame_count(const Scenario& scenario, double fps) {
  return std::max<std::int64_t>(1, std::llround(scenario.config.duration_s * fps));
}

std::vector<ZoneState> ground_truth_states(const Scenario& scenario, const Camera& camera, double fps,
                                           const GroundTruthConfig& config) {
  const std::int64_t n = frame_count(scenario, fps);
  std::vector<ZoneState> states(static_cast<std::size_t>(n), ZoneState::kOutside);
  const auto rank = [](ZoneState s) {
    switch (s) {
      case ZoneState::kInside:
        return 3;
      case ZoneState::kExiting:
        return 2;
      case ZoneState::kApproaching:
        return 1;
      default:
        return 0;
    }
  };
  const double min_px = config.approach_sign_px * camera.height / 540.0;
  for (std::size_t zone = 0; zone < scenario.config.zones.size(); ++zone) {
    double first = std::numeric_limits<double>::infinity(), last = -first, end_sign = first;
    std::vector<const SceneObject*> signs;
    for (const SceneObject& o : scenario.objects) {
      if (o.zone != static_cast<int>(zone)) continue;
      if (o.role == ZoneRole::kChannelizer) first = std::min(first, o.z), last = std::max(last, o.z);
      if (o.role == ZoneRole::kEndOfZone) end_sign = std::min(end_sign, o.z);
      if (o.role == ZoneRole::kAdvanceWarning) signs.push_back(&o);
    }
    if (!std::isfinite(first)) continue;  // a zone without devices has no INSIDE to anchor the states
    const double exit_end =
        std::isfinite(end_sign) ? end_sign : last + config.exit_tail_s * scenario.config.speed_mps;
    bool sign_seen = false;
    for (std::int64_t k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / fps;
      const double z = camera_z_at(scenario, t);
      ZoneState s = ZoneState::kOutside;
      if (z >= first && z <= last) {
        s = ZoneState::kInside;
      } else if (z > last && z < exit_end) {
        s = ZoneState::kExiting;
      } else if (z < first) {
        if (!sign_seen) {
          for (const SceneObject* sign : signs) {
            const auto box = label_box(camera, *sign, z, t);
            if (box && clip_to_frame(*box, camera).height >= min_px) sign_seen = true;
          }
        }
        if (sign_seen) s = ZoneState::kApproaching;
      }
      auto& slot = states[static_cast<std::size_t>(k)];
      if (rank(s) > rank(slot)) slot = s;
    }
  }
  return states;
}

json ground_truth_json(const std::vector<ZoneState>& states, const std::string& clip_name) {
  // Layout of the reference annotations: per clip, per state, a list of INCLUSIVE [first, last] frame
  // ranges. Together the ranges cover every frame exactly once (OUTSIDE included), so the harness can
  // score any per-frame timeline against it. The states are the geometric ones of ground_truth_states:
  // APPROACHING from the first advance warning sign being visible (>= approach_sign_px tall) until the
  // first channelizing device, INSIDE between the first and last device, EXITING until the END ROAD WORK
  // sign is passed (or exit_tail_s after the last device), OUTSIDE otherwise.
  json per_state = {{"approaching", json::array()},
                    {"inside", json::array()},
                    {"exiting", json::array()},
                    {"outside", json::array()}};
  const auto key = [](ZoneState s) {
    switch (s) {
      case ZoneState::kApproaching:
        return "approaching";
      case ZoneState::kInside:
        return "inside";
      case ZoneState::kExiting:
        return "exiting";
      default:
        return "outside";
    }
  };
  std::size_t start = 0;
  for (std::size_t i = 1; i <= states.size(); ++i) {
    if (i == states.size() || states[i] != states[start]) {
      per_state[key(states[start])].push_back({start, i - 1});
      start = i;
    }
  }
  return {{clip_name, std::move(per_state)}};
}

TraceGenerator::TraceGenerator(const Scenario& scenario, const Camera& camera, const TraceConfig& trace,
                               const NoiseConfig& noise)
    : scenario_(scenario), camera_(camera), trace_(trace), noise_(noise) {}

std::vector<Detection> TraceGenerator::clean_detections(double t) const {
  std::vector<Detection> out;
  const double z = camera_z_at(scenario_, t);
  const double px = camera_.height / 540.0;
  for (const SceneObject& o : scenario_.objects) {
    if (o.class_name.empty()) continue;
    const auto full = label_box(camera_, o, z, t);
    if (!full || full->area() <= 0.0) continue;
    const cv::Rect2d vis = clip_to_frame(*full, camera_);
    if (vis.height < trace_.min_box_px * px || vis.area() < trace_.min_visible_fraction * full->area())
      continue;
    Detection d;
    d.class_name = o.class_name;
    d.score =
        static_cast<float>(trace_.score_max * (1.0 - std::exp(-full->height / (trace_.score_size_px * px))));
    d.box = cv::Rect2f(static_cast<float>(vis.x), static_cast<float>(vis.y), static_cast<float>(vis.width),
                       static_cast<float>(vis.height));
    out.push_back(std::move(d));
  }
  return out;
}

FramePerception TraceGenerator::frame(std::int64_t index, double fps) const {
  FramePerception p;
  p.frame = index;
  p.time_sec = static_cast<double>(index) / fps;
  std::vector<Detection> clean = clean_detections(p.time_sec);
  Random rng = Random::stream(scenario_.config.seed ^ static_cast<std::uint32_t>(index * 0x27D4EB2DLL),
                              5U + static_cast<std::uint32_t>(index >> 32));
  const auto clamp01 = [](double v) { return static_cast<float>(std::clamp(v, 0.01, 1.0)); };
  for (Detection& d : clean) {
    if (noise_.miss > 0.0 && rng.bernoulli(noise_.miss)) continue;
    if (noise_.jitter > 0.0) d.score = clamp01(d.score + rng.normal(0.0, noise_.jitter));
    if (noise_.box_jitter > 0.0) {
      const double w = d.box.width, h = d.box.height;
      const double x1 = d.box.x + rng.normal(0.0, noise_.box_jitter) * w;
      const double y1 = d.box.y + rng.normal(0.0, noise_.box_jitter) * h;
      const double x2 = d.box.x + w + rng.normal(0.0, noise_.box_jitter) * w;
      const double y2 = d.box.y + h + rng.normal(0.0, noise_.box_jitter) * h;
      const double W = camera_.width, H = camera_.height;
      const double cx1 = std::clamp(std::min(x1, x2), 0.0, W), cx2 = std::clamp(std::max(x1, x2), 0.0, W);
      const double cy1 = std::clamp(std::min(y1, y2), 0.0, H), cy2 = std::clamp(std::max(y1, y2), 0.0, H);
      d.box = cv::Rect2f(static_cast<float>(cx1), static_cast<float>(cy1), static_cast<float>(cx2 - cx1),
                         static_cast<float>(cy2 - cy1));
    }
    p.detections.push_back(std::move(d));
  }
  const int fps_count = rng.poisson(noise_.false_positives);
  for (int i = 0; i < fps_count; ++i) {
    Detection d;
    d.class_name = kTraceClasses[rng.integer(0, 7)];
    const double h = rng.uniform(8.0, 60.0) * camera_.height / 540.0;
    const double w = h * rng.uniform(0.4, 1.5);
    const double x = rng.uniform(0.0, std::max(1.0, camera_.width - w));
    const double y = rng.uniform(camera_.cy - h, std::max(camera_.cy, camera_.height - h));
    d.box = cv::Rect2f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(w),
                       static_cast<float>(h));
    d.score = clamp01(rng.uniform(0.15, 0.55));
    p.detections.push_back(std::move(d));
  }
  return p;
}

bool has_speed_signs(const Scenario& scenario) {
  for (const SceneObject& o : scenario.objects)
    if (o.speed_mph > 0) return true;
  return false;
}

json speed_truth_json(const Scenario& scenario, const Camera& camera, double fps, double legible_px) {
  const std::int64_t n = frame_count(scenario, fps);
  const double min_px = legible_px * camera.height / 540.0;
  json signs = json::array();
  struct Posted {
    double z;
    int mph;
  };
  std::vector<Posted> posted;
  double zone_end = std::numeric_limits<double>::infinity();
  for (const SceneObject& o : scenario.objects)
    if (o.role == ZoneRole::kEndOfZone) zone_end = std::min(zone_end, o.z);
  int id = 0;
  for (const SceneObject& o : scenario.objects) {
    if (o.speed_mph <= 0) continue;
    // Character height in metres on the face, as drawn in render.cpp.
    double char_m = 0.40;
    std::string kind = "r2_1";
    bool regulatory = true;
    if (o.kind == ObjectKind::kAdvisoryPlaque) char_m = 0.33, kind = "advisory_plaque", regulatory = false;
    if (o.kind == ObjectKind::kDigitalSpeedSign) char_m = 0.56, kind = "digital_sign";
    if (o.kind == ObjectKind::kMessageBoard) char_m = 0.46, kind = "message_board";
    json boxes = json::array();
    std::int64_t first = -1, last = -1, legible = -1;
    // A two-phase board's legible frames per phase: a pass whose value phase is only shown while the board is
    // too small to read cannot be read by anyone (the evaluation reports those passes apart).
    std::int64_t legible_phase[2] = {0, 0};
    for (std::int64_t k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) / fps;
      const double z = camera_z_at(scenario, t);
      const auto full = label_box(camera, o, z, t);
      if (!full || full->area() <= 0.0) continue;
      const cv::Rect2d vis = clip_to_frame(*full, camera);
      if (vis.area() < 0.3 * full->area() || vis.height < 2.0) continue;
      if (first < 0) first = k;
      last = k;
      const auto b = billboard(camera, o, z, t);
      if (legible < 0 && b && char_m * b->s >= min_px) legible = k;
      if (legible >= 0) ++legible_phase[board_shows_second_phase(o, t) ? 1 : 0];
      const auto r1 = [](double v) { return std::round(v * 10.0) / 10.0; };
      boxes.push_back({k, r1(vis.x), r1(vis.y), r1(vis.width), r1(vis.height)});
    }
    json j = {{"id", id++},
              {"kind", kind},
              {"value_mph", o.speed_mph},
              {"regulatory", regulatory},
              {"text", o.text},
              {"z", o.z},
              {"first_frame", first},
              {"last_frame", last},
              {"first_legible_frame", legible},
              {"boxes", std::move(boxes)}};
    if (!o.text_b.empty()) {
      j["text_b"] = o.text_b;
      j["legible_phase_frames"] = {legible_phase[0], legible_phase[1]};
    }
    if (o.kind == ObjectKind::kSpeedLimitSign) {
      j["work_zone_plaque"] = (o.variant & 1U) != 0;
      j["fines_double_plaque"] = (o.variant & 2U) != 0;
    }
    signs.push_back(std::move(j));
    if (regulatory) posted.push_back({o.z, o.speed_mph});
  }
  std::sort(posted.begin(), posted.end(), [](const Posted& a, const Posted& b) { return a.z < b.z; });
  // The limit takes effect where its sign stands; the zone's end (the END ROAD WORK sign) ends it.
  json limits = json::array();
  const auto frame_at = [&](double z) {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::ceil(z / scenario.config.speed_mps * fps)),
                                    0, n);
  };
  for (std::size_t i = 0; i < posted.size(); ++i) {
    const double until = std::min(i + 1 < posted.size() ? posted[i + 1].z : zone_end, zone_end);
    const std::int64_t from = frame_at(posted[i].z), to = frame_at(until) - 1;
    if (to >= from) limits.push_back({{"from_frame", from}, {"to_frame", to}, {"mph", posted[i].mph}});
  }
  return {{"fps", fps},
          {"frames", n},
          {"width", camera.width},
          {"height", camera.height},
          {"legible_px", legible_px},
          {"signs", std::move(signs)},
          {"posted_limit", std::move(limits)}};
}

RenderConfig speed_render_preset(const std::string& name, std::uint32_t seed) {
  RenderConfig r;
  if (name != "speed-degraded") return r;
  Random rng = Random::stream(seed, 8);
  r.noise_std = 5.0;
  switch (rng.integer(0, 4)) {
    case 0:
      r.blur_sigma = rng.uniform(1.0, 1.6);
      break;
    case 1:
      r.rain = rng.uniform(0.5, 1.0), r.blur_sigma = 0.7;
      break;
    case 2:
      r.night = rng.uniform(0.6, 1.0), r.noise_std = 7.0;
      break;
    case 3:
      r.glare = rng.uniform(0.5, 0.9);
      break;
    default:
      r.blur_sigma = 1.0, r.rain = 0.4, r.night = 0.4;
      break;
  }
  r.jpeg_quality = 60;
  return r;
}

std::string render_condition(const RenderConfig& r) {
  std::string out;
  const auto add = [&](bool on, const char* name) {
    if (on) out += (out.empty() ? "" : "+") + std::string(name);
  };
  add(r.rain > 0.0, "rain");
  add(r.night > 0.0, "night");
  add(r.glare > 0.0, "glare");
  add(r.blur_sigma >= 0.9, "blur");
  return out.empty() ? "clear" : out;
}

json render_json(const RenderConfig& r) {
  return {{"condition", render_condition(r)},
          {"blur_sigma", r.blur_sigma},
          {"rain", r.rain},
          {"night", r.night},
          {"glare", r.glare},
          {"noise_std", r.noise_std},
          {"jpeg_quality", r.jpeg_quality}};
}

Status validate(const SynthConfig& c) {
  if (c.width < 64 || c.height < 64 || c.width > 7680 || c.height > 4320)
    return fail("synth: --width/--height must be in [64, 7680] x [64, 4320], got " + std::to_string(c.width) +
                "x" + std::to_string(c.height));
  if (c.width % 2 != 0 || c.height % 2 != 0)
    return fail("synth: --width and --height must be even (MPEG-4 video)");
  if (!(c.fps > 0.0 && c.fps <= 240.0)) return fail("synth: --fps must be in (0, 240]");
  if (!(c.scenario.duration_s > 0.0 && c.scenario.duration_s <= 7200.0))
    return fail("synth: --duration must be in (0, 7200] seconds");
  if (!(c.scenario.speed_mps > 0.0)) return fail("synth: speed must be positive");
  if (!(c.render.noise_std >= 0.0 && c.render.noise_std <= 64.0))
    return fail("synth: --sensor-noise must be in [0, 64]");
  if (c.render.jpeg_quality < 0 || c.render.jpeg_quality > 100)
    return fail("synth: --jpeg-quality must be in [0, 100]");
  if (!(c.render.blur_sigma >= 0.0 && c.render.blur_sigma <= 20.0))
    return fail("synth: --blur must be in [0, 20] pixels");
  for (const auto& [name, v] : {std::pair{"--rain", c.render.rain}, std::pair{"--night", c.render.night},
                                std::pair{"--glare", c.render.glare}})
    if (!(v >= 0.0 && v <= 1.0)) return fail(std::string("synth: ") + name + " must be in [0, 1]");
  const NoiseConfig& n = c.noise;
  if (!(n.miss >= 0.0 && n.miss <= 1.0)) return fail("synth: --noise-miss must be a probability in [0, 1]");
  if (!(n.false_positives >= 0.0 && n.false_positives <= 50.0))
    return fail("synth: --noise-fp must be in [0, 50]");
  if (!(n.jitter >= 0.0 && n.jitter <= 1.0)) return fail("synth: --noise-jitter must be in [0, 1]");
  if (!(n.box_jitter >= 0.0 && n.box_jitter <= 0.5)) return fail("synth: box jitter must be in [0, 0.5]");
  return {};
}

Result<SynthSummary> run_synth(const SynthConfig& config, const std::string& out_dir) {
  if (auto ok = validate(config); !ok) return tl::unexpected(ok.error());
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) return fail(out_dir + ": cannot create output directory");
  const auto t_start = std::chrono::steady_clock::now();

  const Scenario scenario = build_scenario(config.scenario);
  const Camera camera = Camera::for_size(config.width, config.height);
  const std::int64_t n = frame_count(scenario, config.fps);

  const fs::path dir(out_dir);
  const auto write_json = [](const fs::path& path, const json& j) -> Status {
    std::ofstream out(path, std::ios::trunc);
    out << j.dump(2) << '\n';
    if (!out) return fail(path.string() + ": write failed");
    return {};
  };
  json meta = scenario_to_json(scenario);
  meta["video"] = {{"file", config.clip_name}, {"width", config.width}, {"height", config.height},
                   {"fps", config.fps},        {"frames", n},           {"written", config.write_video}};
  meta["camera"] = {
      {"focal_px", camera.focal_px}, {"cx", camera.cx}, {"cy", camera.cy}, {"height_m", camera.height_m}};
  meta["noise"] = {{"miss", config.noise.miss},
                   {"false_positives", config.noise.false_positives},
                   {"jitter", config.noise.jitter},
                   {"box_jitter", config.noise.box_jitter}};
  if (auto ok = write_json(dir / "scenario.json", meta); !ok) return tl::unexpected(ok.error());

  const std::vector<ZoneState> states =
      ground_truth_states(scenario, camera, config.fps, config.ground_truth);
  if (auto ok = write_json(dir / "ground_truth.json", ground_truth_json(states, config.clip_name)); !ok)
    return tl::unexpected(ok.error());

  if (has_speed_signs(scenario)) {
    json truth = speed_truth_json(scenario, camera, config.fps);
    truth["render"] = render_json(config.render);
    if (auto ok = write_json(dir / "speed_truth.json", truth); !ok) return tl::unexpected(ok.error());
  }

  auto writer = PerceptionWriter::create((dir / "perception.jsonl").string());
  if (!writer) return tl::unexpected(writer.error());
  const TraceGenerator trace(scenario, camera, config.trace, config.noise);

  cv::VideoWriter video;
  const std::string video_path = (dir / config.clip_name).string();
  if (config.write_video) {
    video.open(video_path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), config.fps,
               cv::Size(config.width, config.height));
    if (!video.isOpened())
      return fail(video_path + ": cannot open an mp4v video writer (OpenCV built without FFmpeg?)");
  }
  Renderer renderer(scenario, camera, config.render);
  SynthSummary summary;
  cv::Mat frame;
  for (std::int64_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / config.fps;
    if (config.write_video) {
      const auto r0 = std::chrono::steady_clock::now();
      renderer.render(t, frame);
      summary.render_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
      video.write(frame);
      if (config.snapshot_every > 0 && k % config.snapshot_every == 0) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05lld.png", static_cast<long long>(k));
        if (!cv::imwrite((dir / name).string(), frame))
          return fail((dir / name).string() + ": cannot write snapshot");
      }
    }
    if (auto ok = writer->write(trace.frame(k, config.fps)); !ok) return tl::unexpected(ok.error());
    ++summary.frames_in_state[static_cast<std::size_t>(states[static_cast<std::size_t>(k)])];
  }
  summary.frames = n;
  if (config.write_video) {
    video.release();
    if (fs::file_size(video_path, ec) == 0 || ec) return fail(video_path + ": no frames were written");
  }
  summary.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return summary;
}

}  // namespace workzone::synth
