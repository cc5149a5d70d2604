#pragma once
// PP-OCRv4 text detection and recognition on ONNX Runtime. Without ONNX Runtime in the build every
// factory returns an error, so callers and the CLI still compile and report the problem at run time.
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/core/inference_runtime.hpp"
#include "workzone/core/result.hpp"
#include "workzone/speed/ocr_config.hpp"
#include "workzone/speed/text_geometry.hpp"

namespace workzone {

/// The model directory of a config: `model_dir`, or the set-up's .deps/models/ppocr when it is empty.
std::string ocr_model_dir(const OcrConfig& config);

class TextDetector {
 public:
  static Result<TextDetector> load(std::shared_ptr<InferenceRuntime> runtime, const OcrConfig& config);
  TextDetector(TextDetector&&) noexcept;
  TextDetector& operator=(TextDetector&&) noexcept;
  ~TextDetector();

  /// Text boxes in `bgr` pixel coordinates, in reading order.
  Result<std::vector<TextBox>> detect(const cv::Mat& bgr);

  struct Impl;

 private:
  explicit TextDetector(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class TextRecognizer {
 public:
  static Result<TextRecognizer> load(std::shared_ptr<InferenceRuntime> runtime, const OcrConfig& config);
  TextRecognizer(TextRecognizer&&) noexcept;
  TextRecognizer& operator=(TextRecognizer&&) noexcept;
  ~TextRecognizer();

  /// Reads one upright text line (BGR crop).
  Result<DecodedText> recognize(const cv::Mat& bgr_line);

  struct Impl;

 private:
  explicit TextRecognizer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct TextLine {
  TextBox box;
  DecodedText text;
};

/// Detection followed by recognition of every box. Not thread-safe: one Ocr per thread.
class Ocr {
 public:
  static Result<Ocr> load(std::shared_ptr<InferenceRuntime> runtime, const OcrConfig& config);

  Result<std::vector<TextLine>> read(const cv::Mat& bgr);
  TextDetector& detector() { return detector_; }
  TextRecognizer& recognizer() { return recognizer_; }

 private:
  Ocr(TextDetector det, TextRecognizer rec) : detector_(std::move(det)), recognizer_(std::move(rec)) {}
  TextDetector detector_;
  TextRecognizer recognizer_;
};

}  // namespace workzone
