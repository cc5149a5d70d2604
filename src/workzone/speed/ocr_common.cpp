// Parts of the OCR facade that do not depend on ONNX Runtime.
#include <filesystem>

#include "workzone/speed/ocr.hpp"

namespace workzone {

std::string ocr_model_dir(const OcrConfig& config) {
  if (!config.model_dir.empty()) return config.model_dir;
  return (std::filesystem::path(WORKZONE_DEPS_DIR) / "models" / "ppocr").string();
}

Result<Ocr> Ocr::load(std::shared_ptr<InferenceRuntime> runtime, const OcrConfig& config) {
  auto det = TextDetector::load(runtime, config);
  if (!det) return tl::unexpected(det.error());
  auto rec = TextRecognizer::load(runtime, config);
  if (!rec) return tl::unexpected(rec.error());
  return Ocr(std::move(*det), std::move(*rec));
}

Result<std::vector<TextLine>> Ocr::read(const cv::Mat& bgr) {
  auto boxes = detector_.detect(bgr);
  if (!boxes) return tl::unexpected(boxes.error());
  std::vector<TextLine> lines;
  for (const auto& box : *boxes) {
    cv::Mat crop = crop_text_box(bgr, box);
    if (crop.empty()) continue;
    auto text = recognizer_.recognize(crop);
    if (!text) return tl::unexpected(text.error());
    lines.push_back({box, std::move(*text)});
  }
  return lines;
}

}  // namespace workzone
