// Per-frame cost of the sign proposal searches that run on the frame thread of the speed stage (the
// half-resolution HSV planes, the LED panel search, the white-sign search) on 960x540 generated frames of
// a drive with digital signs and message boards. These run every frame, unlike OCR.
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "workzone/speed/led_panels.hpp"
#include "workzone/speed/white_signs.hpp"
#include "workzone/synth/render.hpp"
#include "workzone/synth/scenario.hpp"

namespace {

std::vector<cv::Mat> drive_frames() {
  auto config = workzone::synth::scenario_preset("speed-mixed", 7);
  const auto scenario = workzone::synth::build_scenario(*config);
  workzone::synth::Renderer renderer(scenario, workzone::synth::Camera::for_size(960, 540),
                                     workzone::synth::RenderConfig{});
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 1200; k += 40) {
    cv::Mat img;
    renderer.render(k / 30.0, img);
    frames.push_back(img);
  }
  return frames;
}

void BM_SignProposals(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto frames = drive_frames();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto hsv = workzone::half_res_hsv(frames[i++ % frames.size()]);
    auto panels = workzone::led_panel_proposals(hsv);
    auto signs = workzone::white_sign_proposals(hsv);
    benchmark::DoNotOptimize(panels);
    benchmark::DoNotOptimize(signs);
  }
}
BENCHMARK(BM_SignProposals)->Unit(benchmark::kMillisecond);

}  // namespace
