#pragma once
// The half-resolution HSV planes the sign proposal searches (led_panels, white_signs) work on, computed
// once per frame for both.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace workzone {

struct HalfResHsv {
  double scale = 1.0;  // small pixels per native pixel: 0.5 above 640 px width, else 1
  cv::Mat h, s, v;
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
  return out;
}

}  // namespace workzone
