#include "workzone/verify/context_verifier.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>

#include <opencv2/imgproc.hpp>

namespace workzone {
namespace {

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

bool is_channelization(std::string_view name) {
  // The ROADWork channelization classes (the default cue group of the same name).
  for (std::string_view c :
       {"Cone", "Drum", "Barricade", "Barrier", "Fence", "Vertical Panel", "Tubular Marker"})
    if (name == c) return true;
  return false;
}

}  // namespace

ContextVerifier::ContextVerifier(ContextVerifierConfig config, const CueDetectorConfig& colours)
    : config_(config),
      orange_red_h_lo_(colours.orange_red_h_lo),
      orange_h_hi_(colours.orange_h_hi),
      orange_s_min_(colours.orange_s_min),
      orange_v_min_(colours.orange_v_min) {}

Result<ContextFeatures> ContextVerifier::features(const cv::Mat& bgr,
                                                  const std::vector<Detection>& detections,
                                                  bool with_pixels) {
  if (bgr.empty()) return fail("context verifier: empty frame");
  if (bgr.type() != CV_8UC3) return fail("context verifier: expected an 8-bit 3-channel BGR frame");
  const ContextVerifierConfig& c = config_;
  ContextFeatures f;
  if (with_pixels) f.wedge_orange_ratio = wedge_orange_ratio(bgr);

  const double horizon = c.horizon_frac * bgr.rows;
  const double band = bgr.rows - horizon;
  const double half_width = bgr.cols / 2.0;
  for (const Detection& d : detections) {
    if (!is_channelization(d.class_name)) continue;
    const double closeness = std::clamp((d.box.y + d.box.height - horizon) / band, 0.0, 1.0);
    const double lateral =
        std::clamp(std::abs(d.box.x + d.box.width / 2.0 - half_width) / half_width, 0.0, 1.0);
    f.alongside = std::max(f.alongside, closeness * lateral);
  }
  return f;
}

double ContextVerifier::wedge_orange_ratio(const cv::Mat& bgr) {
  const ContextVerifierConfig& c = config_;
  const int W = std::min(c.process_width, bgr.cols);
  const int H = std::max(2, static_cast<int>(std::lround(static_cast<double>(bgr.rows) * W / bgr.cols)));
  cv::resize(bgr, small_, cv::Size(W, H), 0, 0, cv::INTER_AREA);
  cv::cvtColor(small_, hsv_, cv::COLOR_BGR2HSV);
  cv::inRange(hsv_, cv::Scalar(0, orange_s_min_, orange_v_min_), cv::Scalar(orange_h_hi_, 255, 255), mask_);
  cv::inRange(hsv_, cv::Scalar(orange_red_h_lo_, orange_s_min_, orange_v_min_), cv::Scalar(179, 255, 255),
              tmp_);
  cv::bitwise_or(mask_, tmp_, mask_);
  const int top = std::clamp(static_cast<int>(std::lround(c.horizon_frac * H)), 0, H - 1);
  const int side = std::max(1, static_cast<int>(std::lround(c.lateral_frac * W)));
  const cv::Rect left(0, top, side, H - top);
  const cv::Rect right(W - side, top, side, H - top);
  const double wedge_pixels = static_cast<double>(left.area() + right.area());
  return (cv::countNonZero(mask_(left)) + cv::countNonZero(mask_(right))) / wedge_pixels;
}

double ContextVerifier::score_of(const ContextFeatures& f) const {
  const ContextVerifierConfig& c = config_;
  const double pixel = sigmoid(c.pixel_k * (f.wedge_orange_ratio - c.pixel_center));
  const double alongside = sigmoid(c.alongside_k * (f.alongside - c.alongside_center));
  return c.pixel_weight * pixel + (1.0 - c.pixel_weight) * alongside;
}

Result<double> ContextVerifier::verify(const cv::Mat& bgr, const std::vector<Detection>& detections) {
  auto f = features(bgr, detections, /*with_pixels=*/config_.pixel_weight > 0.0);
  if (!f) return tl::unexpected(f.error());
  return score_of(*f);
}

}  // namespace workzone
