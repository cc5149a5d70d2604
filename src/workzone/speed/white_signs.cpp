#include "workzone/speed/white_signs.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace workzone {

std::vector<cv::Rect2f> white_sign_proposals(const cv::Mat& bgr, const WhiteSignConfig& c) {
  return white_sign_proposals(half_res_hsv(bgr), c);
}

std::vector<cv::Rect2f> white_sign_proposals(const HalfResHsv& hsv, const WhiteSignConfig& c) {
  std::vector<cv::Rect2f> out;
  if (hsv.empty()) return out;
  const double scale = hsv.scale;
  // No closing of the white mask: it would bridge the one-pixel gap to a white post or a neighbouring sign.
  // The face's border keeps it one component around its text.
  const cv::Mat& white_px = hsv.white;
  const cv::Mat& stats = hsv.white_stats;
  const int n = stats.rows;
  const cv::Rect frame(0, 0, hsv.cols(), hsv.rows());
  for (int i = 1; i < n; ++i) {
    const cv::Rect r(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                     stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    if (r.height < c.min_height_px * scale || r.height > c.max_height_px * scale) continue;
    const double aspect = static_cast<double>(r.height) / r.width;
    if (aspect < c.min_aspect || aspect > c.max_aspect) continue;
    if (r.x <= 1 || r.y <= 1 || r.br().x >= hsv.cols() - 1 || r.br().y >= hsv.rows() - 1) continue;
    if (stats.at<int>(i, cv::CC_STAT_AREA) < c.min_fill * r.area()) continue;
    const cv::Rect inner(r.x + r.width / 6, r.y + r.height / 8, std::max(1, r.width - r.width / 3),
                         std::max(1, r.height - r.height / 4));
    // Small black text is grey at half resolution: whatever is not white face inside it is text.
    const double text = 1.0 - cv::countNonZero(white_px(inner)) / static_cast<double>(inner.area());
    if (text < c.min_text || text > c.max_text) continue;
    // A digital speed-limit sign is a white face too, with its LED panel dark and hardly white in the lower
    // half: the LED panel search proposes those, as digital signs. An R2-1's numerals are dark too once the
    // sign is 45 px tall (lower half > 0.3 dark in 18 of 20 frames of a generated drive), but around them
    // the face stays white (0.42 on average, against 0.04-0.08 on digital signs 30 px and taller).
    const cv::Rect lower(inner.x, r.y + r.height / 2, inner.width, std::max(1, r.height / 2 - r.height / 8));
    const double lower_area = lower.area();
    if (cv::countNonZero(hsv.v(lower) < 70) > 0.3 * lower_area &&
        cv::countNonZero(white_px(lower)) < 0.2 * lower_area)
      continue;
    const cv::Rect ring = cv::Rect(r.x - 2, r.y - 2, r.width + 4, r.height + 4) & frame;
    const double ring_white = (cv::countNonZero(white_px(ring)) - cv::countNonZero(white_px(r))) /
                              std::max(1.0, static_cast<double>(ring.area() - r.area()));
    if (ring_white > c.max_ring_white) continue;
    const auto s = static_cast<float>(1.0 / scale);
    out.emplace_back(static_cast<float>(r.x) * s, static_cast<float>(r.y) * s,
                     static_cast<float>(r.width) * s, static_cast<float>(r.height) * s);
  }
  std::sort(out.begin(), out.end(),
            [](const cv::Rect2f& a, const cv::Rect2f& b) { return a.area() > b.area(); });
  return out;
}

}  // namespace workzone
