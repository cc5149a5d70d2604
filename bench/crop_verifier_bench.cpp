// The learned crop verifier on real proposals: the cue detector on a shared clip, then the verifier per
// frame (its per-track cache included, as in a run), and the model on a batch of N crops without the cache.
#include <benchmark/benchmark.h>
#include <opencv2/videoio.hpp>

#include "workzone/detect/cue_detector.hpp"
#include "workzone/verify/crop_verifier.hpp"

namespace {

struct Clip {
  std::vector<cv::Mat> frames;
  std::vector<std::vector<workzone::Detection>> proposals;
};

const Clip& clip() {
  static const Clip c = [] {
    Clip out;
    cv::VideoCapture cap(std::string(WORKZONE_SHARED_DIR) + "/data/clips/boston.mp4");
    workzone::CueDetector detector;
    cv::Mat f;
    while (out.frames.size() < 300 && cap.read(f)) {
      auto d = detector.detect(f);
      out.proposals.push_back(d ? *d : std::vector<workzone::Detection>{});
      out.frames.push_back(f.clone());
    }
    return out;
  }();
  return c;
}

std::shared_ptr<workzone::InferenceRuntime> runtime() {
  static auto rt = workzone::InferenceRuntime::create();
  return rt ? *rt : nullptr;
}

// Per frame, as `workzone run` calls it (the median frame re-classifies few proposals).
void BM_CropVerifierPerFrame(benchmark::State& state) {
  const Clip& c = clip();
  if (c.frames.empty()) {
    state.SkipWithError("../shared/data/clips/boston.mp4 not found");
    return;
  }
  auto v = workzone::CropVerifier::create(runtime(), {});
  if (!v) {
    state.SkipWithError(v.error().message.c_str());
    return;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    auto d = (*v)->step(c.frames[i], c.proposals[i], static_cast<double>(i) / 30.0);
    benchmark::DoNotOptimize(d);
    if (++i == c.frames.size()) {
      i = 0;
      (*v)->reset();
    }
  }
  state.counters["crops_per_frame"] = benchmark::Counter(
      static_cast<double>((*v)->stats().classified) / static_cast<double>((*v)->stats().frames));
}
BENCHMARK(BM_CropVerifierPerFrame)->Unit(benchmark::kMicrosecond);

// N new proposals every frame (no track reuse): the model's cost per batch.
void BM_CropVerifierBatch(benchmark::State& state) {
  const Clip& c = clip();
  if (c.frames.empty()) {
    state.SkipWithError("../shared/data/clips/boston.mp4 not found");
    return;
  }
  workzone::CropVerifierConfig cfg;
  cfg.reverify_s = 0.0;
  auto v = workzone::CropVerifier::create(runtime(), cfg);
  if (!v) {
    state.SkipWithError(v.error().message.c_str());
    return;
  }
  std::vector<workzone::Detection> props;
  for (int k = 0; k < state.range(0); ++k)
    props.push_back({"Cone", 0.5F, cv::Rect2f(static_cast<float>(40 + 30 * k), 200.0F, 20.0F, 36.0F)});
  double t = 0.0;
  for (auto _ : state) {
    auto d = (*v)->step(c.frames.front(), props, t += 1.0);
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_CropVerifierBatch)->Arg(1)->Arg(8)->Arg(16)->Unit(benchmark::kMicrosecond);

}  // namespace
