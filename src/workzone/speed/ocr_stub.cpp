// Without ONNX Runtime the OCR reports that it is unavailable instead of failing to link.
#ifndef WORKZONE_HAVE_ORT
#include "workzone/speed/ocr.hpp"

namespace workzone {

struct TextDetector::Impl {};
struct TextRecognizer::Impl {};

namespace {
const char* kNoOrt = "this build has no ONNX Runtime (run scripts/setup.sh and reconfigure)";
}

TextDetector::TextDetector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TextDetector::TextDetector(TextDetector&&) noexcept = default;
TextDetector& TextDetector::operator=(TextDetector&&) noexcept = default;
TextDetector::~TextDetector() = default;
Result<TextDetector> TextDetector::load(std::shared_ptr<InferenceRuntime>, const OcrConfig&) {
  return fail(kNoOrt);
}
Result<std::vector<TextBox>> TextDetector::detect(const cv::Mat&) { return fail(kNoOrt); }

TextRecognizer::TextRecognizer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TextRecognizer::TextRecognizer(TextRecognizer&&) noexcept = default;
TextRecognizer& TextRecognizer::operator=(TextRecognizer&&) noexcept = default;
TextRecognizer::~TextRecognizer() = default;
Result<TextRecognizer> TextRecognizer::load(std::shared_ptr<InferenceRuntime>, const OcrConfig&) {
  return fail(kNoOrt);
}
Result<DecodedText> TextRecognizer::recognize(const cv::Mat&) { return fail(kNoOrt); }

}  // namespace workzone
#endif
