#include "workzone/speed/text_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <opencv2/imgproc.hpp>

namespace workzone {
namespace {

// PaddleOCR's get_mini_boxes: corners of a rotated rect ordered TL, TR, BR, BL by x then y.
std::array<cv::Point2f, 4> ordered_corners(const cv::RotatedRect& rect) {
  std::array<cv::Point2f, 4> p;
  rect.points(p.data());
  std::sort(p.begin(), p.end(), [](const cv::Point2f& a, const cv::Point2f& b) { return a.x < b.x; });
  cv::Point2f tl = p[0];
  cv::Point2f bl = p[1];
  if (p[1].y < p[0].y) std::swap(tl, bl);
  cv::Point2f tr = p[2];
  cv::Point2f br = p[3];
  if (p[3].y < p[2].y) std::swap(tr, br);
  return {tl, tr, br, bl};
}

float box_score(const cv::Mat& prob, const std::array<cv::Point2f, 4>& corners) {
  auto xmin = static_cast<float>(prob.cols);
  float xmax = 0;
  auto ymin = static_cast<float>(prob.rows);
  float ymax = 0;
  for (const auto& c : corners) {
    xmin = std::min(xmin, c.x);
    xmax = std::max(xmax, c.x);
    ymin = std::min(ymin, c.y);
    ymax = std::max(ymax, c.y);
  }
  const int x0 = std::clamp(static_cast<int>(std::floor(xmin)), 0, prob.cols - 1);
  const int x1 = std::clamp(static_cast<int>(std::ceil(xmax)), 0, prob.cols - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(ymin)), 0, prob.rows - 1);
  const int y1 = std::clamp(static_cast<int>(std::ceil(ymax)), 0, prob.rows - 1);
  cv::Mat mask = cv::Mat::zeros(y1 - y0 + 1, x1 - x0 + 1, CV_8U);
  std::vector<cv::Point> poly;
  for (const auto& c : corners)
    poly.emplace_back(cvRound(c.x - static_cast<float>(x0)), cvRound(c.y - static_cast<float>(y0)));
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(1));
  return static_cast<float>(cv::mean(prob(cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1)), mask)[0]);
}

}  // namespace

cv::Rect2f TextBox::bounds() const {
  float xmin = corners[0].x;
  float xmax = xmin;
  float ymin = corners[0].y;
  float ymax = ymin;
  for (const auto& c : corners) {
    xmin = std::min(xmin, c.x);
    xmax = std::max(xmax, c.x);
    ymin = std::min(ymin, c.y);
    ymax = std::max(ymax, c.y);
  }
  return {xmin, ymin, xmax - xmin, ymax - ymin};
}

std::vector<TextBox> db_boxes(const cv::Mat& prob, cv::Size image_size, const DbParams& params) {
  CV_Assert(prob.type() == CV_32F);
  std::vector<TextBox> boxes;
  if (prob.empty()) return boxes;
  cv::Mat bitmap = prob > params.threshold;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(bitmap, contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
  const float sx = static_cast<float>(image_size.width) / static_cast<float>(prob.cols);
  const float sy = static_cast<float>(image_size.height) / static_cast<float>(prob.rows);
  const std::size_t n =
      std::min<std::size_t>(contours.size(), static_cast<std::size_t>(params.max_candidates));
  for (std::size_t i = 0; i < n; ++i) {
    if (contours[i].size() < 3) continue;
    cv::RotatedRect rect = cv::minAreaRect(contours[i]);
    if (std::min(rect.size.width, rect.size.height) < 3.0F) continue;
    const auto kernel = ordered_corners(rect);
    const float score = box_score(prob, kernel);
    if (score < params.box_threshold) continue;
    // For a rectangle, pyclipper's offset by d grows each side by d, so width and height grow by 2d.
    const double area = static_cast<double>(rect.size.area());
    const double perimeter = 2.0 * (rect.size.width + rect.size.height);
    const auto d = static_cast<float>(area * params.unclip_ratio / perimeter);
    cv::RotatedRect grown(rect.center, cv::Size2f(rect.size.width + 2 * d, rect.size.height + 2 * d),
                          rect.angle);
    if (std::min(grown.size.width, grown.size.height) < 5.0F) continue;
    TextBox box;
    box.corners = ordered_corners(grown);
    for (auto& c : box.corners) {
      c.x = std::clamp(c.x * sx, 0.0F, static_cast<float>(image_size.width - 1));
      c.y = std::clamp(c.y * sy, 0.0F, static_cast<float>(image_size.height - 1));
    }
    box.score = score;
    boxes.push_back(box);
  }
  // Reading order: by top edge, and boxes within 10 px vertically are ordered left to right.
  std::sort(boxes.begin(), boxes.end(), [](const TextBox& a, const TextBox& b) {
    if (std::abs(a.corners[0].y - b.corners[0].y) < 10.0F) return a.corners[0].x < b.corners[0].x;
    return a.corners[0].y < b.corners[0].y;
  });
  return boxes;
}

cv::Mat crop_text_box(const cv::Mat& image, const TextBox& box) {
  const auto& p = box.corners;
  const auto w = static_cast<float>(std::max(cv::norm(p[0] - p[1]), cv::norm(p[2] - p[3])));
  const auto h = static_cast<float>(std::max(cv::norm(p[0] - p[3]), cv::norm(p[1] - p[2])));
  if (w < 1.0F || h < 1.0F) return {};
  const std::array<cv::Point2f, 4> dst{cv::Point2f(0, 0), cv::Point2f(w, 0), cv::Point2f(w, h),
                                       cv::Point2f(0, h)};
  const cv::Mat m = cv::getPerspectiveTransform(p.data(), dst.data());
  cv::Mat out;
  cv::warpPerspective(image, out, m, cv::Size(cvRound(w), cvRound(h)), cv::INTER_CUBIC, cv::BORDER_REPLICATE);
  if (static_cast<double>(out.rows) >= 1.5 * out.cols) cv::rotate(out, out, cv::ROTATE_90_COUNTERCLOCKWISE);
  return out;
}

std::vector<char> ascii_class_mask(const std::vector<std::string>& keys) {
  std::vector<char> mask(keys.size() + 2, 1);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const std::string& key = keys[k];
    mask[k + 1] = key.size() == 1 && key[0] >= 0x20 && key[0] < 0x7F;
  }
  return mask;
}

DecodedText ctc_greedy_decode(const float* probs, int steps, int classes,
                              const std::vector<std::string>& keys, const std::vector<char>* allowed) {
  DecodedText out;
  int prev = 0;
  const bool masked = allowed != nullptr && static_cast<int>(allowed->size()) == classes;
  for (int t = 0; t < steps; ++t) {
    const float* row = probs + static_cast<std::ptrdiff_t>(t) * classes;
    int best = 0;
    if (masked) {
      for (int c = 1; c < classes; ++c)
        if ((*allowed)[static_cast<std::size_t>(c)] && row[c] > row[best]) best = c;
    } else {
      best = static_cast<int>(std::max_element(row, row + classes) - row);
    }
    const float p = row[best];
    if (best != 0 && best == prev) {
      out.char_confidences.back() = std::max(out.char_confidences.back(), p);
    } else if (best != 0) {
      const auto k = static_cast<std::size_t>(best - 1);
      out.text += k < keys.size() ? keys[k] : std::string(" ");
      out.char_confidences.push_back(p);
    }
    prev = best;
  }
  if (!out.char_confidences.empty()) {
    float sum = 0;
    for (float c : out.char_confidences) sum += c;
    out.confidence = sum / static_cast<float>(out.char_confidences.size());
  }
  return out;
}

Result<std::vector<std::string>> load_ocr_keys(const std::string& path) {
  std::ifstream in(path);
  if (!in) return fail("cannot open OCR character list " + path);
  std::vector<std::string> keys;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    keys.push_back(line);
  }
  if (keys.empty()) return fail("OCR character list " + path + " is empty");
  return keys;
}

}  // namespace workzone
