#include "workzone/speed/led_reconstruct.hpp"

#include <algorithm>
#include <map>

#include <opencv2/imgproc.hpp>

namespace workzone {

std::vector<cv::Mat> align_crops(const std::vector<cv::Mat>& crops) {
  std::vector<cv::Mat> out;
  if (crops.empty()) return out;
  const cv::Mat& ref = crops[crops.size() / 2];
  cv::Mat ref_grey;
  cv::cvtColor(ref, ref_grey, cv::COLOR_BGR2GRAY);
  ref_grey.convertTo(ref_grey, CV_32F);
  cv::Mat window;
  cv::createHanningWindow(window, ref.size(), CV_32F);
  for (const auto& crop : crops) {
    cv::Mat c;
    cv::resize(crop, c, ref.size(), 0, 0, cv::INTER_LINEAR);
    if (&crop == &ref) {
      out.push_back(c);
      continue;
    }
    cv::Mat grey;
    cv::cvtColor(c, grey, cv::COLOR_BGR2GRAY);
    grey.convertTo(grey, CV_32F);
    const cv::Point2d shift = cv::phaseCorrelate(ref_grey, grey, window);
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -shift.x, 0, 1, -shift.y);
    cv::Mat warped;
    cv::warpAffine(c, warped, m, ref.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    out.push_back(warped);
  }
  return out;
}

cv::Mat pool_crops(const std::vector<cv::Mat>& aligned, LedPooling pooling) {
  if (aligned.empty()) return {};
  if (pooling == LedPooling::kMax) {
    cv::Mat out = aligned[0].clone();
    for (std::size_t i = 1; i < aligned.size(); ++i) cv::max(out, aligned[i], out);
    return out;
  }
  cv::Mat out(aligned[0].size(), aligned[0].type());
  const std::size_t n = aligned.size();
  std::vector<uchar> values(n);
  const int channels = aligned[0].channels();
  for (int y = 0; y < out.rows; ++y) {
    uchar* dst = out.ptr<uchar>(y);
    for (int x = 0; x < out.cols * channels; ++x) {
      for (std::size_t i = 0; i < n; ++i) values[i] = aligned[i].ptr<uchar>(y)[x];
      std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n / 2), values.end());
      dst[x] = values[n / 2];
    }
  }
  return out;
}

DecodedText vote_characters(const std::vector<DecodedText>& reads) {
  std::map<std::size_t, int> lengths;
  for (const auto& r : reads)
    if (!r.text.empty() && r.char_confidences.size() == r.text.size()) ++lengths[r.text.size()];
  if (lengths.empty()) return {};
  const std::size_t len = std::max_element(lengths.begin(), lengths.end(), [](const auto& a, const auto& b) {
                            return a.second < b.second;
                          })->first;
  DecodedText out;
  int voters = 0;
  for (const auto& r : reads) voters += r.text.size() == len && r.char_confidences.size() == len ? 1 : 0;
  for (std::size_t i = 0; i < len; ++i) {
    std::map<char, float> score;
    float total = 0;
    for (const auto& r : reads) {
      if (r.text.size() != len || r.char_confidences.size() != len) continue;
      score[r.text[i]] += r.char_confidences[i];
      total += r.char_confidences[i];
    }
    const auto best = std::max_element(score.begin(), score.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
    out.text += best->first;
    out.char_confidences.push_back(total > 0 ? best->second / static_cast<float>(voters) : 0.0F);
  }
  float sum = 0;
  for (float c : out.char_confidences) sum += c;
  out.confidence =
      out.char_confidences.empty() ? 0.0F : sum / static_cast<float>(out.char_confidences.size());
  return out;
}

}  // namespace workzone
