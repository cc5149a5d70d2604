#include "workzone/output/overlay.hpp"

#include <algorithm>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace workzone {
namespace {

cv::Scalar state_colour(ZoneState s) {
  switch (s) {
    case ZoneState::kOutside:
      return {90, 160, 60};
    case ZoneState::kApproaching:
      return {0, 200, 255};
    case ZoneState::kInside:
      return {0, 90, 255};
    case ZoneState::kExiting:
      return {220, 160, 60};
  }
  return {128, 128, 128};
}

const cv::Scalar kGroupColours[] = {
    {0, 140, 255}, {0, 220, 255}, {255, 200, 0}, {80, 255, 80}, {255, 120, 255}};

}  // namespace

cv::Mat OverlayRenderer::render(const cv::Mat& frame, const std::vector<Detection>& detections,
                                const TemporalOutput& row, const SpeedColumns& speed) {
  cv::Mat canvas = frame.clone();
  const double font = std::clamp(canvas.cols / 1400.0, 0.35, 1.0);
  for (const Detection& d : detections) {
    const int g = scorer_.group_of(d.class_name);
    const cv::Scalar colour = g >= 0 ? kGroupColours[g % 5] : cv::Scalar(200, 200, 200);
    cv::rectangle(canvas, d.box, colour, 2);
    char label[96];
    std::snprintf(label, sizeof label, "%s %.2f", d.class_name.c_str(), d.score);
    cv::putText(canvas, label,
                cv::Point(static_cast<int>(d.box.x), std::max(12, static_cast<int>(d.box.y) - 4)),
                cv::FONT_HERSHEY_SIMPLEX, font, colour, 1, cv::LINE_AA);
  }

  const int banner_h = static_cast<int>(34 * std::max(1.0, font * 1.6));
  cv::rectangle(canvas, cv::Rect(0, 0, canvas.cols, banner_h), state_colour(row.state), cv::FILLED);
  char text[160];
  std::snprintf(text, sizeof text, "%s   c_ema %.2f   c_yolo %.2f   t %.1fs", to_string(row.state), row.c_ema,
                row.c_yolo, row.time_sec);
  cv::putText(canvas, text, cv::Point(10, banner_h - 10), cv::FONT_HERSHEY_SIMPLEX, font * 1.5,
              cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  std::string limit;
  if (speed.speed_limit_mph) limit = "LIMIT " + std::to_string(*speed.speed_limit_mph) + " mph";
  if (speed.pending_limit_mph)
    limit += (limit.empty() ? "" : "  ") + std::string("AHEAD ") + std::to_string(*speed.pending_limit_mph);
  if (speed.advisory_mph)
    limit += (limit.empty() ? "" : "  ") + std::string("ADVISORY ") + std::to_string(*speed.advisory_mph);
  if (!limit.empty()) {
    int base = 0;
    const cv::Size sz = cv::getTextSize(limit, cv::FONT_HERSHEY_SIMPLEX, font * 1.5, 2, &base);
    cv::putText(canvas, limit, cv::Point(canvas.cols - sz.width - 10, banner_h - 10),
                cv::FONT_HERSHEY_SIMPLEX, font * 1.5, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  }

  history_.push_back({row.time_sec, row.c_yolo, row.c_ema});
  while (!history_.empty() && history_.front().t < row.time_sec - config_.plot_window_s) history_.pop_front();
  draw_plot(canvas, row.time_sec);
  return canvas;
}

void OverlayRenderer::draw_plot(cv::Mat& canvas, double now) {
  const int h = std::min(config_.plot_height, canvas.rows / 3);
  const cv::Rect area(0, canvas.rows - h, canvas.cols, h);
  cv::Mat roi = canvas(area);
  cv::Mat shade(roi.size(), roi.type(), cv::Scalar(20, 20, 20));
  cv::addWeighted(roi, 0.35, shade, 0.65, 0, roi);
  const auto y_of = [&](double v) { return static_cast<int>(h - 4 - std::clamp(v, 0.0, 1.0) * (h - 8)); };
  const auto x_of = [&](double t) {
    return static_cast<int>((1.0 - (now - t) / config_.plot_window_s) * (canvas.cols - 1));
  };
  const std::pair<double, cv::Scalar> lines[] = {{thresholds_.approach_threshold, {0, 200, 255}},
                                                 {thresholds_.entry_threshold, {0, 90, 255}},
                                                 {thresholds_.exit_threshold, {220, 160, 60}}};
  for (const auto& [v, colour] : lines) {
    for (int x = 0; x < canvas.cols; x += 12) cv::line(roi, {x, y_of(v)}, {x + 6, y_of(v)}, colour, 1);
  }
  for (std::size_t i = 1; i < history_.size(); ++i) {
    const auto& a = history_[i - 1];
    const auto& b = history_[i];
    cv::line(roi, {x_of(a.t), y_of(a.c_yolo)}, {x_of(b.t), y_of(b.c_yolo)}, cv::Scalar(160, 160, 160), 1,
             cv::LINE_AA);
    cv::line(roi, {x_of(a.t), y_of(a.c_ema)}, {x_of(b.t), y_of(b.c_ema)}, cv::Scalar(255, 255, 255), 2,
             cv::LINE_AA);
  }
  cv::putText(roi, "c_yolo (grey)  c_ema (white)", {6, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
}

Status OverlayVideoWriter::write(const cv::Mat& frame) {
  if (!writer_.isOpened()) {
    writer_.open(path_, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps_, frame.size());
    if (!writer_.isOpened()) return fail(path_ + ": cannot open overlay video for writing");
  }
  writer_.write(frame);
  return {};
}

}  // namespace workzone
