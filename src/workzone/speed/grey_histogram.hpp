#pragma once
// Percentiles of grey levels, for thresholds relative to a frame or a crop (how bright white is tonight, how
// dark black is under glare).
#include <array>
#include <cmath>

#include <opencv2/core.hpp>

namespace workzone {

/// Grey-level histogram of an 8-bit single-channel image, for its percentiles.
class GreyHistogram {
 public:
  explicit GreyHistogram(const cv::Mat& grey) : total_(static_cast<long>(grey.total())) {
    for (int y = 0; y < grey.rows; ++y) {
      const auto* p = grey.ptr<uchar>(y);
      for (int x = 0; x < grey.cols; ++x) ++counts_[p[x]];
    }
  }
  /// Only the pixels where the 8-bit `mask` (the size of `grey`) is non-zero.
  GreyHistogram(const cv::Mat& grey, const cv::Mat& mask) {
    CV_Assert(mask.type() == CV_8U && mask.size() == grey.size());
    for (int y = 0; y < grey.rows; ++y) {
      const auto* p = grey.ptr<uchar>(y);
      const auto* m = mask.ptr<uchar>(y);
      for (int x = 0; x < grey.cols; ++x)
        if (m[x] != 0) ++counts_[p[x]], ++total_;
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
