#pragma once
// Model-independent halves of PP-OCR: DB post-processing, CTC decoding, line crops. They are split from the
// ONNX Runtime code so they build and are tested without the runtime.
#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/core/result.hpp"

namespace workzone {

/// A detected text region: four corners (top-left, top-right, bottom-right, bottom-left) in image pixels.
struct TextBox {
  std::array<cv::Point2f, 4> corners;
  float score = 0.0F;  // mean DB probability inside the box
  cv::Rect2f bounds() const;
};

struct DbParams {
  double threshold = 0.3;
  double box_threshold = 0.5;
  double unclip_ratio = 1.5;
  int max_candidates = 1000;
};

/// DB post-processing of a probability map (CV_32F, values in [0,1]); boxes are scaled to an image of
/// `image_size`. Sorted top-to-bottom, then left-to-right (PaddleOCR's reading order).
std::vector<TextBox> db_boxes(const cv::Mat& prob, cv::Size image_size, const DbParams& params);

/// Perspective crop of one box, rotated upright when it is much taller than wide (vertical text).
cv::Mat crop_text_box(const cv::Mat& image, const TextBox& box);

struct DecodedText {
  std::string text;                     // UTF-8
  std::vector<float> char_confidences;  // one per decoded character (the max probability over its run)
  float confidence = 0.0F;              // mean of char_confidences; 0 for an empty string
};

/// CTC greedy decoding of a [steps x classes] row-major probability matrix. Class 0 is the blank, 1..N are
/// keys[i-1], N+1 is the space. With `allowed` (one flag per class; blank and space are always allowed),
/// each step's argmax is taken over the allowed classes only.
DecodedText ctc_greedy_decode(const float* probs, int steps, int classes,
                              const std::vector<std::string>& keys,
                              const std::vector<char>* allowed = nullptr);

/// One flag per recognition class (blank, keys..., space): true for the blank, the space and every key that
/// is printable ASCII. US sign legends are ASCII; the PP-OCR vocabulary's 6,000 CJK characters only turn
/// small blurred digits into noise.
std::vector<char> ascii_class_mask(const std::vector<std::string>& keys);

/// Reads ppocr_keys_v1.txt with getline, so the last line without a newline counts (6623 keys).
Result<std::vector<std::string>> load_ocr_keys(const std::string& path);

}  // namespace workzone
