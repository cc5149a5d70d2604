// OCR latency on this machine: recognition per text line and detection on a 960 px frame.
#include <optional>
#include <utility>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "workzone/speed/ocr.hpp"
#include "workzone/speed/sign_reader.hpp"
#include "workzone/speed/speed_reader.hpp"

namespace {

std::optional<workzone::Ocr>& shared_ocr(int threads,
                                         int rec_min_width = workzone::OcrConfig{}.rec_min_width) {
  static std::optional<workzone::Ocr> ocr;  // benchmark fixtures need one loaded model across iterations
  static std::pair<int, int> loaded{0, 0};
  if (!ocr || loaded != std::pair{threads, rec_min_width}) {
    ocr.reset();
    auto runtime = workzone::InferenceRuntime::create();
    if (!runtime) return ocr;
    workzone::OcrConfig config;
    config.threads = threads;
    config.rec_min_width = rec_min_width;
    auto model = workzone::Ocr::load(*runtime, config);
    if (model) ocr.emplace(std::move(*model));
    loaded = {threads, rec_min_width};
  }
  return ocr;
}

cv::Mat line_image() {
  cv::Mat img(70, 420, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, "SPEED LIMIT 45", cv::Point(12, 50), cv::FONT_HERSHEY_SIMPLEX, 1.5, cv::Scalar(0, 0, 0), 3,
              cv::LINE_AA);
  return img;
}

cv::Mat frame_image() {
  cv::Mat img(540, 960, CV_8UC3, cv::Scalar(90, 110, 100));
  cv::randn(img, cv::Scalar(100, 110, 100), cv::Scalar(25, 25, 25));
  const cv::Mat line = line_image();
  line.copyTo(img(cv::Rect(100, 80, line.cols, line.rows)));
  line.copyTo(img(cv::Rect(450, 300, line.cols, line.rows)));
  return img;
}

// A 48x320 input, as the README's timing table names it: the line is ~290 px wide at height 48.
void BM_OcrRecognizeLine(benchmark::State& state) {
  auto& ocr = shared_ocr(static_cast<int>(state.range(0)), 320);
  if (!ocr) {
    state.SkipWithError("PP-OCR models or ONNX Runtime missing (run scripts/setup.sh)");
    return;
  }
  const cv::Mat line = line_image();
  for (auto _ : state) benchmark::DoNotOptimize(ocr->recognizer().recognize(line));
}
BENCHMARK(BM_OcrRecognizeLine)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// A short line, as an R2-1's numeral or a digital sign's panel is read: its resized width (~100 px) is padded
// to rec_min_width, so the padding is most of what the model computes.
void BM_OcrRecognizeNumeral(benchmark::State& state) {
  auto& ocr = shared_ocr(1, static_cast<int>(state.range(0)));
  if (!ocr) {
    state.SkipWithError("PP-OCR models or ONNX Runtime missing (run scripts/setup.sh)");
    return;
  }
  cv::Mat numeral(70, 140, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(numeral, "45", cv::Point(20, 58), cv::FONT_HERSHEY_SIMPLEX, 2.0, cv::Scalar(0, 0, 0), 5,
              cv::LINE_AA);
  for (auto _ : state) benchmark::DoNotOptimize(ocr->recognizer().recognize(numeral));
}
BENCHMARK(BM_OcrRecognizeNumeral)
    ->Arg(320)
    ->Arg(160)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_OcrDetect960(benchmark::State& state) {
  auto& ocr = shared_ocr(static_cast<int>(state.range(0)));
  if (!ocr) {
    state.SkipWithError("PP-OCR models or ONNX Runtime missing (run scripts/setup.sh)");
    return;
  }
  const cv::Mat frame = frame_image();
  for (auto _ : state) benchmark::DoNotOptimize(ocr->detector().detect(frame));
}
BENCHMARK(BM_OcrDetect960)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// The speed stage's full-frame pass (detection, recognition of every line, grouping): the whole frame (0),
// or the zoom window upscaled to the detector's 960 px (1), which every other pass reads instead.
void BM_FullFramePass(benchmark::State& state) {
  auto& ocr = shared_ocr(1);
  if (!ocr) {
    state.SkipWithError("PP-OCR models or ONNX Runtime missing (run scripts/setup.sh)");
    return;
  }
  workzone::SignReader reader(*ocr, workzone::OcrConfig{});
  const cv::Mat frame = frame_image();
  const cv::Rect window =
      state.range(0) == 1 ? workzone::zoom_window(workzone::SpeedConfig{}, frame.size()) : cv::Rect();
  for (auto _ : state)
    benchmark::DoNotOptimize(window.empty() ? reader.read_frame(frame) : reader.read_window(frame, window));
}
BENCHMARK(BM_FullFramePass)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
