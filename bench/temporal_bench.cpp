// Throughput of the temporal stages on a replayed trace (issue target: > 20,000 frames/s).
#include <random>

#include <benchmark/benchmark.h>

#include "workzone/detect/perception_io.hpp"
#include "workzone/temporal/temporal_core.hpp"

namespace {

std::vector<workzone::FramePerception> make_trace(int n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  const char* classes[] = {"Cone",         "Drum",   "Arrow Board",
                           "Work Vehicle", "Worker", "Temporary Traffic Control Sign"};
  std::vector<workzone::FramePerception> trace;
  for (int f = 0; f < n; ++f) {
    workzone::FramePerception p{f, f / 30.0, {}, std::nullopt};
    for (int k = 0; k < 8; ++k)
      p.detections.push_back({classes[k % 6], static_cast<float>(u(rng)), cv::Rect2f(10, 10, 30, 30)});
    trace.push_back(std::move(p));
  }
  return trace;
}

void BM_TemporalCoreStep(benchmark::State& state) {
  const auto trace = make_trace(54000);
  for (auto _ : state) {
    workzone::TemporalCore core{workzone::TemporalConfig{}};
    for (const auto& p : trace) benchmark::DoNotOptimize(core.step(p));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(trace.size()));
}
BENCHMARK(BM_TemporalCoreStep)->Unit(benchmark::kMillisecond);

void BM_PerceptionLineParse(benchmark::State& state) {
  const auto trace = make_trace(1000);
  std::vector<std::string> lines;
  for (const auto& p : trace) lines.push_back(workzone::format_perception_line(p));
  for (auto _ : state) {
    for (const auto& l : lines) benchmark::DoNotOptimize(workzone::parse_perception_line(l, "bench"));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(lines.size()));
}
BENCHMARK(BM_PerceptionLineParse)->Unit(benchmark::kMillisecond);

}  // namespace
