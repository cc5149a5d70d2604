#pragma once
// Percentiles of grey levels, for thresholds relative to a frame or a crop (how bright white is tonight, how
// dark black is under glare).
#include <array>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace workzone {

/// Grey-level histogram of an 8-bit single-channel image, for its percentiles.
class GreyHistogram {
 public:
  explicit GreyHistogram(const cv::Mat& grey) : GreyHistogram(grey, cv::Mat()) {}
  /// Only the pixels where the 8-bit `mask` (the size of `grey`; empty: all) is non-zero.
  GreyHistogram(const cv::Mat& grey, const cv::Mat& mask) {
    CV_Assert(grey.type() == CV_8U);
    CV_Assert(mask.empty() || (mask.type() == CV_8U && mask.size() == grey.size()));
    if (grey.empty()) return;
    const int channel = 0, bins = 256;
    const float range[] = {0.0F, 256.0F};
    const float* ranges[] = {range};
    cv::Mat hist;
    cv::calcHist(&grey, 1, &channel, mask, hist, 1, &bins, ranges);
    for (int level = 0; level < bins; ++level) {
      counts_[static_cast<std::size_t>(level)] = std::lround(hist.at<float>(level));
      total_ += counts_[static_cast<std::size_t>(level)];
    }
  }
  /// The lowest level with at least `fraction` of the pixels at or below it.
  int percentile(double fraction) const {
    const auto need = static_cast<long>(std::ceil(fraction * static_cast<double>(total_)));
    long below = 0;
    for (int level = 0; level < 256; ++level)
      if ((below += counts_[level]) >= need) return level;
    return 255;
  }

 private:
  long total_ = 0;
  std::array<long, 256> counts_{};
};

}  // namespace workzone
