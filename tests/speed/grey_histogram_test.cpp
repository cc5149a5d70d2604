#include <gtest/gtest.h>

#include "workzone/speed/grey_histogram.hpp"

namespace workzone {
namespace {

// 100 pixels: 10 at grey 20, 40 at 100, 50 at 200, in rows of 10.
cv::Mat three_levels() {
  cv::Mat grey(10, 10, CV_8U, cv::Scalar(200));
  grey.row(0).setTo(20);
  grey.rowRange(1, 5).setTo(100);
  return grey;
}

TEST(GreyHistogram, PercentileIsTheLowestLevelHoldingThatFraction) {
  const GreyHistogram h(three_levels());
  EXPECT_EQ(h.percentile(0.05), 20);
  EXPECT_EQ(h.percentile(0.10), 20);
  EXPECT_EQ(h.percentile(0.30), 100);
  EXPECT_EQ(h.percentile(0.50), 100);
  EXPECT_EQ(h.percentile(0.60), 200);
  EXPECT_EQ(h.percentile(1.00), 200);
}

TEST(GreyHistogram, CountsOnlyTheViewOfARegion) {
  const cv::Mat grey = three_levels();
  const GreyHistogram h(grey(cv::Rect(0, 5, 10, 5)));  // the rows at 200 only
  EXPECT_EQ(h.percentile(0.05), 200);
}

TEST(GreyHistogram, CountsOnlyThePixelsOfAMask) {
  const cv::Mat grey = three_levels();
  cv::Mat mask = cv::Mat::zeros(grey.size(), CV_8U);
  mask.rowRange(0, 2).setTo(255);  // 10 pixels at 20, 10 at 100
  const GreyHistogram h(grey, mask);
  EXPECT_EQ(h.percentile(0.50), 20);
  EXPECT_EQ(h.percentile(0.51), 100);
  EXPECT_EQ(h.percentile(1.00), 100);
}

}  // namespace
}  // namespace workzone
