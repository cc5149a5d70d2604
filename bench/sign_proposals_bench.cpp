// Per-frame cost of the sign proposal searches that run on the frame thread of the speed stage (the
// half-resolution HSV planes, the LED panel search, the white-sign search) on 960x540 generated frames of
// a drive with digital signs and message boards, by day and at night (where the LED panel search runs a
// second pass). These run every frame, unlike OCR.
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "workzone/speed/led_panels.hpp"
#include "workzone/speed/white_signs.hpp"
#include "workzone/synth/render.hpp"
#include "workzone/synth/scenario.hpp"

namespace {

std::vector<cv::Mat> drive_frames(const workzone::synth::RenderConfig& render) {
  auto config = workzone::synth::scenario_preset("speed-mixed", 7);
  const auto scenario = workzone::synth::build_scenario(*config);
  workzone::synth::Renderer renderer(scenario, workzone::synth::Camera::for_size(960, 540), render);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 1200; k += 40) {
    cv::Mat img;
    renderer.render(k / 30.0, img);
    frames.push_back(img);
  }
  return frames;
}

void BM_SignProposals(benchmark::State& state, const workzone::synth::RenderConfig& render) {
  cv::setNumThreads(1);
  const auto frames = drive_frames(render);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto hsv = workzone::half_res_hsv(frames[i++ % frames.size()]);
    auto panels = workzone::led_panel_proposals(hsv);
    auto signs = workzone::white_sign_proposals(hsv);
    benchmark::DoNotOptimize(panels);
    benchmark::DoNotOptimize(signs);
  }
}
BENCHMARK_CAPTURE(BM_SignProposals, day, workzone::synth::RenderConfig{})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SignProposals, night,
                  workzone::synth::RenderConfig{.noise_std = 7.0, .jpeg_quality = 60, .night = 0.9})
    ->Unit(benchmark::kMillisecond);

}  // namespace
