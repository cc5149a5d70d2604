// How long one calibration candidate takes: replay + score on 100 clips of 900 frames (the issue asks for
// well under a second per parameter set).
#include <benchmark/benchmark.h>

#include "workzone/eval/calibrate.hpp"
#include "workzone/eval/synthetic_clips.hpp"

namespace {

void BM_ScoreOneParameterSet_100x900(benchmark::State& state) {
  const auto clips = workzone::eval::make_synthetic_clips(100, 42);
  const workzone::TemporalConfig config;
  const workzone::eval::Objective objective;
  for (auto _ : state) {
    auto score = workzone::eval::score_config(config, clips, {}, objective);
    benchmark::DoNotOptimize(score);
  }
  state.counters["frames"] = benchmark::Counter(100.0 * 900.0 * static_cast<double>(state.iterations()),
                                                benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScoreOneParameterSet_100x900)->Unit(benchmark::kMillisecond);

void BM_EvaluateVideoMetrics_900(benchmark::State& state) {
  const auto clips = workzone::eval::make_synthetic_clips(1, 7);
  workzone::eval::VideoPrediction pred;
  pred.fps = 30.0;
  pred.states = workzone::eval::replay_states(workzone::TemporalConfig{}, clips[0]);
  const workzone::eval::EvalOptions options;
  for (auto _ : state) {
    auto m = workzone::eval::evaluate_video(clips[0].gt, pred, options);
    benchmark::DoNotOptimize(m);
  }
}
BENCHMARK(BM_EvaluateVideoMetrics_900)->Unit(benchmark::kMicrosecond);

}  // namespace
