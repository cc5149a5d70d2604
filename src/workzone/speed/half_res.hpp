#pragma once
// The half-resolution planes the sign proposal searches (led_panels, white_signs) work on, computed once
// per frame for both: HSV, the white-face mask and its connected components.
#include <algorithm>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "workzone/speed/grey_histogram.hpp"

namespace workzone {

struct HalfResHsv {
  double scale = 1.0;  // small pixels per native pixel: 0.5 above 640 px width, else 1
  cv::Mat h, s, v;
  // Sign-face white: bright and nearly unsaturated. Saturation below 40 of 255: a pale sky near the horizon
  // is 50-65 and, at 60, joined the small signs in front of it into one component (an R2-1 20-45 px tall on
  // a generated drive was proposed in 1 of 22 frames; at 40 in 15). The white of 92 of the 95 real R2-1
  // crops in ../shared/data/sign-crops is below 40 (median saturation of their brightest 40%: 9).
  cv::Mat white;
  static constexpr int kDaylightWhiteLevel = 150;
  int white_level = kDaylightWhiteLevel;  // the V above which `white` counts a pixel; lower in dark frames
  int median_level = 0;                   // the frame's median V
  cv::Mat white_stats;  // connectedComponentsWithStats of `white` (8-connected); row 0 is the background
  bool empty() const { return v.empty(); }
  int rows() const { return v.rows; }
  int cols() const { return v.cols; }
};

inline HalfResHsv half_res_hsv(const cv::Mat& bgr) {
  HalfResHsv out;
  if (bgr.empty() || bgr.channels() != 3) return out;
  out.scale = bgr.cols > 640 ? 0.5 : 1.0;
  cv::Mat small, hsv;
  cv::resize(bgr, small, cv::Size(), out.scale, out.scale, cv::INTER_AREA);
  cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);
  cv::Mat ch[3];
  cv::split(hsv, ch);
  out.h = ch[0];
  out.s = ch[1];
  out.v = ch[2];
  // Bright means bright for this frame: at night a sign face lit by headlights is V 100-180 with its text
  // between, and averaged with it at half size mostly below 120 (the legend band of a 30-45 px digital sign
  // on a generated night drive was specks at 120, one component at ~100). So the level sits above the
  // frame's median, 0.45 of the way to its 99th percentile, within [90, 150]: daylight frames of the
  // generated drives stay at 150, and of sampled frames of the 10 shared dash-cam clips all but 5 (141-149);
  // a night frame (99th percentile ~152, median ~31) gets 90; below 90 grey road and dusk scenery would be
  // face. Rain at dusk (99th percentile ~185 from glints and LEDs, median ~61) gets ~116: at 0.55 (~129) the
  // face of a digital sign 25-45 px tall (V 90-130 at half size) was no face, and dev drives read 5 of the
  // 10 regulatory signs of that condition, at 0.45 7 (0.35: 6; night drives 9 of 15 at either).
  const GreyHistogram histogram(out.v);
  const int p99 = histogram.percentile(0.99);
  const int median = histogram.percentile(0.5);
  out.median_level = median;
  out.white_level = std::clamp(median + static_cast<int>(0.45 * std::max(0, p99 - median)), 90,
                               HalfResHsv::kDaylightWhiteLevel);
  out.white = (out.v > out.white_level) & (out.s < 40);
  cv::Mat labels, centroids;
  cv::connectedComponentsWithStats(out.white, labels, out.white_stats, centroids, 8, CV_32S);
  return out;
}

}  // namespace workzone
