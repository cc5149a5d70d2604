#pragma once
// Shared by the speed tests: frames of a generated drive around one sign, with the drive's clean detections
// and the sign's entry of speed_truth.json, and a SpeedReader on the installed models.
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "workzone/speed/speed_reader.hpp"
#include "workzone/synth/synth.hpp"

namespace workzone {

/// Frames of one generated drive around one sign, with its clean detections.
struct Clip {
  synth::Scenario scenario;
  nlohmann::json sign;
  std::vector<cv::Mat> frames;
  std::vector<FramePerception> perception;
};

// The speed-degraded preset's night and rain-at-dusk conditions.
inline const synth::RenderConfig kNight{.noise_std = 7.0, .jpeg_quality = 60, .night = 0.9};
inline const synth::RenderConfig kRainAtDusk{
    .noise_std = 5.0, .jpeg_quality = 60, .blur_sigma = 1.0, .rain = 0.4, .night = 0.4};

/// The sign's box in speed_truth.json at `frame`; empty when it has none there.
inline cv::Rect2f truth_box(const nlohmann::json& sign, std::int64_t frame) {
  for (const auto& b : sign["boxes"])
    if (b[0].get<std::int64_t>() == frame)
      return {b[1].get<float>(), b[2].get<float>(), b[3].get<float>(), b[4].get<float>()};
  return {};
}

/// The last `max_frames` frames in which the `nth` sign of `kind` is visible, rendered with `render`.
inline Clip render_clip(const std::string& preset, std::uint32_t seed, const std::string& kind,
                        int max_frames, int nth = 0, const synth::RenderConfig& render = {}) {
  Clip clip;
  auto config = synth::scenario_preset(preset, seed);
  EXPECT_TRUE(config.has_value());
  clip.scenario = synth::build_scenario(*config);
  const synth::Camera cam = synth::Camera::for_size(960, 540);
  const auto truth = synth::speed_truth_json(clip.scenario, cam, 30.0);
  for (const auto& s : truth["signs"])
    if (s["kind"] == kind && nth-- == 0) {
      clip.sign = s;
      break;
    }
  EXPECT_FALSE(clip.sign.is_null()) << "no " << kind << " in " << preset;
  if (clip.sign.is_null()) return clip;
  synth::Renderer renderer(clip.scenario, cam, render);
  const synth::TraceGenerator trace(clip.scenario, cam, synth::TraceConfig{}, synth::NoiseConfig::none());
  const std::int64_t last = clip.sign["last_frame"].get<std::int64_t>();
  const std::int64_t first = std::max<std::int64_t>(0, last - max_frames + 1);
  for (std::int64_t k = first; k <= last; ++k) {
    cv::Mat img;
    renderer.render(static_cast<double>(k) / 30.0, img);
    clip.frames.push_back(img);
    clip.perception.push_back(trace.frame(k, 30.0));
  }
  return clip;
}

inline std::unique_ptr<SpeedReader> make_reader(SpeedReaderMode mode, const SpeedConfig& config = {}) {
  auto runtime = InferenceRuntime::create();
  EXPECT_TRUE(runtime) << runtime.error().message;
  auto reader = SpeedReader::create(*runtime, config, mode);
  EXPECT_TRUE(reader) << reader.error().message;
  return reader ? std::move(*reader) : nullptr;
}

}  // namespace workzone
