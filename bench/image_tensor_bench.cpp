// The shared 224 px pre-processing of the CLIP verifier and the scene classifier (PIL-style resampling,
// centre crop, mean/std, NCHW) on dash-cam frame sizes.
#include <random>

#include <benchmark/benchmark.h>

#include "workzone/core/image_tensor.hpp"

namespace {

void BM_ImageTensor(benchmark::State& state) {
  cv::Mat frame(static_cast<int>(state.range(1)), static_cast<int>(state.range(0)), CV_8UC3);
  cv::randu(frame, cv::Scalar::all(0), cv::Scalar::all(255));
  const workzone::ImageTensorSpec spec = workzone::clip_tensor_spec();
  std::vector<float> out;
  for (auto _ : state) {
    workzone::image_to_tensor(frame, spec, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_ImageTensor)->Args({722, 406})->Args({1920, 1080})->Unit(benchmark::kMillisecond);

}  // namespace
