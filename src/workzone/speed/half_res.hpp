#pragma once
// The half-resolution planes the sign proposal searches (led_panels, white_signs) work on, computed once
// per frame for both: HSV, the white-face mask and its connected components.
#include <algorithm>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace workzone {

struct HalfResHsv {
  double scale = 1.0;  // small pixels per native pixel: 0.5 above 640 px width, else 1
  cv::Mat h, s, v;
  // Sign-face white: bright and nearly unsaturated. Saturation below 40 of 255: a pale sky near the horizon
  // is 50-65 and, at 60, joined the small signs in front of it into one component (an R2-1 20-45 px tall on
  // a generated drive was proposed in 1 of 22 frames; at 40 in 15). The white of 92 of the 95 real R2-1
  // crops in ../shared/data/sign-crops is below 40 (median saturation of their brightest 40%: 9).
  cv::Mat white;
  int white_level = 150;  // the V above which `white` counts a pixel
  cv::Mat white_stats;    // connectedComponentsWithStats of `white` (8-connected); row 0 is the background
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
  // Bright means bright for this frame: a face lit by headlights at night is V 165-180 in a frame whose 99th
  // percentile is ~150, and averaged with its text at half size mostly below 150 (an R2-1 20-60 px tall on a
  // generated night drive was never proposed). 0.75 x the 99th percentile, within [120, 150]: daylight
  // frames have theirs at 220-255, and below 120 grey road and dusk scenery would be face.
  int histogram[256] = {};
  for (int y = 0; y < out.v.rows; ++y) {
    const auto* p = out.v.ptr<uchar>(y);
    for (int x = 0; x < out.v.cols; ++x) ++histogram[p[x]];
  }
  const auto total = static_cast<long>(out.v.total());
  long above = 0;
  int p99 = 255;
  while (p99 > 0 && (above += histogram[p99]) < total / 100) --p99;
  out.white_level = std::clamp(p99 * 3 / 4, 120, 150);
  out.white = (out.v > out.white_level) & (out.s < 40);
  cv::Mat labels, centroids;
  cv::connectedComponentsWithStats(out.white, labels, out.white_stats, centroids, 8, CV_32S);
  return out;
}

}  // namespace workzone
