#include "workzone/speed/led_panels.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace workzone {

std::vector<LedPanel> led_panel_proposals(const cv::Mat& bgr, const LedPanelConfig& c) {
  std::vector<LedPanel> out;
  if (bgr.empty() || bgr.channels() != 3) return out;
  const double scale = bgr.cols > 640 ? 0.5 : 1.0;
  cv::Mat small, hsv;
  cv::resize(bgr, small, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);
  std::vector<cv::Mat> ch;
  cv::split(hsv, ch);
  const cv::Mat& v = ch[2];
  // Unlit panel: dark and not strongly coloured (dark foliage and shadows are green or blue-ish).
  cv::Mat dark = (v < c.dark_level) & (ch[1] < 140);
  cv::Mat lit = v > c.lit_level;
  cv::Mat white = (v > 150) & (ch[1] < 60);
  // The lit text leaves holes and gaps in the panel; closing joins the panel around it.
  cv::morphologyEx(dark, dark, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  const cv::Mat panelish = dark | lit;  // the panel with its lit text
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(dark, labels, stats, centroids, 8, CV_32S);
  const double min_h = c.min_height_px * scale;
  for (int i = 1; i < n; ++i) {
    const int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH);
    int h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    // A narrow dark post or frame below the panel joins its component: the panel ends at the first row
    // that is no longer mostly dark across its width.
    for (int row = y + std::max(2, h / 3); row < y + h; ++row) {
      if (cv::countNonZero(panelish(cv::Rect(x, row, w, 1))) < w / 2) {
        h = row - y;
        break;
      }
    }
    if (h < min_h || h > c.max_height_frac * small.rows) continue;
    const double aspect = static_cast<double>(w) / h;
    if (aspect < c.min_aspect || aspect > c.max_aspect) continue;
    if (x <= 0 || y <= 0 || x + w >= small.cols || y + h >= small.rows) continue;  // cut by the frame edge
    const cv::Rect r(x, y, w, h);
    const double area = static_cast<double>(r.area());
    const double fill = cv::countNonZero(panelish(r)) / area;
    const double dark_frac = cv::countNonZero(dark(r)) / area;
    const double lit_frac = cv::countNonZero(lit(r)) / area;
    if (fill < c.min_fill || dark_frac < c.min_dark || lit_frac < c.min_lit || lit_frac > c.max_lit) continue;
    // A digital speed-limit sign: the panel sits in a white face whose upper part carries the legend.
    const int strip = std::max(3, h / 3);  // the face just above the panel: the legend's lower line
    const cv::Rect above = cv::Rect(x, y - strip, w, strip) & cv::Rect(0, 0, small.cols, small.rows);
    LedPanel p;
    cv::Rect2f box(static_cast<float>(x), static_cast<float>(y), static_cast<float>(w),
                   static_cast<float>(h));
    if (above.height == strip && cv::countNonZero(white(above)) > 0.35 * above.area()) {
      p.digital = true;
      // The face reaches up over the legend: rows that are still partly white, up to 1.5 panel heights.
      int top = y - strip;
      while (top > 0 && top > y - 3 * h / 2 && cv::countNonZero(white(cv::Rect(x, top - 1, w, 1))) > w / 4)
        --top;
      const float fw = static_cast<float>(w), fh = static_cast<float>(y + h - top);
      box = cv::Rect2f(static_cast<float>(x) - 0.1F * fw, static_cast<float>(top) - 0.04F * fh, 1.2F * fw,
                       1.12F * fh);
    }
    const auto s = static_cast<float>(1.0 / scale);
    p.box = cv::Rect2f(box.x * s, box.y * s, box.width * s, box.height * s);
    out.push_back(p);
  }
  std::sort(out.begin(), out.end(),
            [](const LedPanel& a, const LedPanel& b) { return a.box.area() > b.box.area(); });
  return out;
}

}  // namespace workzone
