// CueDetector per-frame cost on real 722x406 frames (target: <= 8 ms median on one core).
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "workzone/detect/cue_detector.hpp"

namespace {

void BM_CueDetectorRealFrames(benchmark::State& state) {
  const std::string clip = std::string(WORKZONE_SHARED_DIR) + "/data/clips/san_francisco.mp4";
  if (!std::filesystem::exists(clip)) {
    state.SkipWithError("../shared/data/clips absent; skipping the cue detector benchmark");
    return;
  }
  cv::setNumThreads(1);  // the budget is for one core
  std::vector<cv::Mat> frames;
  cv::VideoCapture cap(clip);
  cv::Mat f;
  // Every 4th of the first 480 frames: approach, cones alongside, arrow board truck.
  for (int i = 0; i < 480 && cap.read(f); ++i)
    if (i % 4 == 0) frames.push_back(f.clone());
  workzone::CueDetector detector;
  std::size_t i = 0;
  for (auto _ : state) {
    auto dets = detector.detect(frames[i++ % frames.size()]);
    benchmark::DoNotOptimize(dets);
  }
}
BENCHMARK(BM_CueDetectorRealFrames)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
