#include "workzone/eval/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "workzone/config/config.hpp"

namespace workzone::eval {
namespace fs = std::filesystem;

namespace {

// The reference overlay's banner colours (BGR), so plots and videos read the same.
const cv::Scalar kStateColour[4] = {{0, 128, 0}, {0, 165, 255}, {0, 0, 255}, {255, 0, 255}};
const cv::Scalar kBlack{0, 0, 0};
const cv::Scalar kGrey{160, 160, 160};
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45, cv::Scalar colour = kBlack) {
  cv::putText(img, s, at, kFont, scale, colour, 1, cv::LINE_AA);
}

std::string num(double v, int digits = 2) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::int64_t last_frame(const StateIntervals& s) {
  std::int64_t last = 0;
  for (const auto& [k, l] : s) {
    for (const auto& iv : l) last = std::max(last, iv.end);
  }
  return last;
}

void band(cv::Mat& img, const std::vector<std::uint8_t>& labels, cv::Rect area) {
  const auto n = static_cast<double>(labels.size());
  for (int x = 0; x < area.width; ++x) {
    const auto f = static_cast<std::size_t>(std::min(n - 1, std::floor(x * n / area.width)));
    cv::line(img, {area.x + x, area.y}, {area.x + x, area.y + area.height - 1}, kStateColour[labels[f]]);
  }
  cv::rectangle(img, area, kBlack);
}

}  // namespace

cv::Mat plot_video_timeline(const std::string& title, const StateIntervals& gt, const VideoPrediction& pred,
                            const StateMachineConfig& thresholds) {
  const bool curves = !pred.curves.frame.empty();
  const int w = 1200;
  const int left = 110;
  const int right = 20;
  const int pw = w - left - right;
  const int h = curves ? 430 : 190;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  text(img, title, {10, 22}, 0.5);
  const std::int64_t total = std::max(last_frame(gt), last_frame(pred.states)) + 1;
  const auto g = paint_labels(gt, total);
  const auto p = paint_labels(pred.states, total);
  band(img, g, {left, 40, pw, 34});
  band(img, p, {left, 84, pw, 34});
  text(img, "ground truth", {10, 62});
  text(img, "predicted", {10, 106});
  // Legend.
  int lx = left;
  for (int s = 0; s < 4; ++s) {
    cv::rectangle(img, {lx, 130, 14, 14}, kStateColour[s], cv::FILLED);
    text(img, kStateNames[s], {lx + 20, 142});
    lx += 140;
  }
  auto x_of = [&](double frame) {
    return left + static_cast<int>(std::lround(frame / static_cast<double>(total) * pw));
  };
  if (curves) {
    const cv::Rect area{left, 165, pw, 230};
    cv::rectangle(img, area, kBlack);
    auto y_of = [&](double v) {
      return area.y + area.height - static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * area.height));
    };
    for (double t = 0.0; t <= 1.0001; t += 0.25) text(img, num(t), {left - 40, y_of(t) + 4}, 0.4);
    const struct {
      double v;
      const char* name;
    } lines[] = {{thresholds.approach_threshold, "approach"},
                 {thresholds.entry_threshold, "entry"},
                 {thresholds.exit_threshold, "exit"}};
    for (const auto& l : lines) {
      for (int x = area.x; x < area.x + area.width; x += 12) {
        cv::line(img, {x, y_of(l.v)}, {std::min(x + 6, area.x + area.width), y_of(l.v)}, kGrey);
      }
      text(img, std::string(l.name) + " " + num(l.v), {10, y_of(l.v) + 4}, 0.38, {90, 90, 90});
    }
    auto draw = [&](const std::vector<double>& ys, cv::Scalar colour, int thickness) {
      std::vector<cv::Point> pts;
      for (std::size_t i = 0; i < ys.size(); ++i) {
        if (!std::isfinite(ys[i])) continue;
        pts.emplace_back(x_of(static_cast<double>(pred.curves.frame[i])), y_of(ys[i]));
      }
      if (pts.size() > 1) cv::polylines(img, pts, false, colour, thickness, cv::LINE_AA);
    };
    draw(pred.curves.c_yolo, {200, 150, 60}, 1);
    draw(pred.curves.c_ema, {30, 30, 30}, 2);
    cv::line(img, {left + pw - 250, 180}, {left + pw - 225, 180}, {200, 150, 60}, 2);
    text(img, "c_yolo", {left + pw - 218, 184});
    cv::line(img, {left + pw - 140, 180}, {left + pw - 115, 180}, {30, 30, 30}, 2);
    text(img, "c_ema", {left + pw - 108, 184});
  }
  // Frame axis.
  const int axis_y = h - 12;
  for (int k = 0; k <= 10; ++k) {
    const double f = static_cast<double>(total) * k / 10.0;
    text(img, std::to_string(static_cast<long long>(f)), {x_of(f) - 12, axis_y}, 0.38);
  }
  return img;
}

cv::Mat plot_tolerance_curve(const EvalReport& report, const EvalOptions& options) {
  const int w = 640;
  const int h = 420;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Rect area{70, 40, 520, 310};
  cv::rectangle(img, area, kBlack);
  text(img, "Transition matching vs tolerance (summary means)", {70, 25}, 0.5);
  const int max_tol =
      options.tolerance_table.empty()
          ? 1
          : std::max(1, *std::max_element(options.tolerance_table.begin(), options.tolerance_table.end()));
  auto x_of = [&](double t) { return area.x + static_cast<int>(std::lround(t / max_tol * area.width)); };
  auto y_of = [&](double v) {
    return area.y + area.height - static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * area.height));
  };
  for (double t = 0.0; t <= 1.0001; t += 0.2) {
    text(img, num(t, 1), {area.x - 35, y_of(t) + 4}, 0.4);
    cv::line(img, {area.x, y_of(t)}, {area.x + area.width, y_of(t)}, {230, 230, 230});
  }
  for (const int tol : options.tolerance_table)
    text(img, std::to_string(tol), {x_of(tol) - 6, area.y + area.height + 18}, 0.4);
  text(img, "tolerance (frames)", {area.x + area.width / 2 - 60, h - 20}, 0.45);
  const struct {
    const char* metric;
    cv::Scalar colour;
  } series[] = {{"transition_precision", {200, 80, 0}},
                {"transition_recall", {0, 140, 0}},
                {"transition_accuracy", {0, 0, 200}}};
  int legend_y = area.y + 20;
  for (const auto& s : series) {
    std::vector<cv::Point> pts;
    for (const int tol : options.tolerance_table) {
      const auto it = report.summary.find(std::string(s.metric) + "_tol" + std::to_string(tol) + "_mean");
      if (it == report.summary.end() || !it->second) continue;
      pts.emplace_back(x_of(tol), y_of(*it->second));
    }
    if (pts.size() > 1) cv::polylines(img, pts, false, s.colour, 2, cv::LINE_AA);
    for (const auto& pt : pts) cv::circle(img, pt, 4, s.colour, cv::FILLED, cv::LINE_AA);
    cv::line(img, {area.x + 10, legend_y}, {area.x + 35, legend_y}, s.colour, 2);
    text(img, s.metric, {area.x + 42, legend_y + 4}, 0.42);
    legend_y += 20;
  }
  return img;
}

cv::Mat plot_pareto(const std::vector<ParetoPoint>& points, double max_fa, const std::string& title) {
  const int w = 640;
  const int h = 460;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Rect area{70, 40, 540, 350};
  cv::rectangle(img, area, kBlack);
  text(img, title, {70, 25}, 0.5);
  double xmax = max_fa * 2.0;
  for (const auto& p : points) xmax = std::max(xmax, p.false_activations_per_hour);
  // Keep the constraint region readable: far-off candidates are drawn at the right edge.
  xmax = std::max(1.0, std::min(xmax, 10.0 * max_fa) * 1.05);
  auto x_of = [&](double v) {
    return area.x + static_cast<int>(std::lround(std::min(v, xmax) / xmax * area.width));
  };
  auto y_of = [&](double v) {
    return area.y + area.height - static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * area.height));
  };
  for (double t = 0.0; t <= 1.0001; t += 0.2) text(img, num(t, 1), {area.x - 35, y_of(t) + 4}, 0.4);
  for (int k = 0; k <= 5; ++k)
    text(img, num(xmax * k / 5, 0), {x_of(xmax * k / 5) - 8, area.y + area.height + 18}, 0.4);
  text(img, "false activations per hour", {area.x + area.width / 2 - 100, h - 15}, 0.45);
  text(img, "event F1", {5, area.y - 8}, 0.45);
  cv::line(img, {x_of(max_fa), area.y}, {x_of(max_fa), area.y + area.height}, {0, 0, 200}, 1, cv::LINE_AA);
  text(img, "limit " + num(max_fa, 1) + "/h", {x_of(max_fa) + 4, area.y + 15}, 0.4, {0, 0, 200});
  for (const auto& p : points) {
    cv::circle(img, {x_of(p.false_activations_per_hour), y_of(p.event_f1)}, 2, {170, 170, 170}, cv::FILLED);
  }
  // Pareto front: lowest false activations for rising F1.
  std::vector<ParetoPoint> sorted = points;
  std::sort(sorted.begin(), sorted.end(), [](const ParetoPoint& a, const ParetoPoint& b) {
    return a.false_activations_per_hour != b.false_activations_per_hour
               ? a.false_activations_per_hour < b.false_activations_per_hour
               : a.event_f1 > b.event_f1;
  });
  std::vector<cv::Point> front;
  double best = -1;
  for (const auto& p : sorted) {
    if (p.event_f1 > best) {
      best = p.event_f1;
      front.emplace_back(x_of(p.false_activations_per_hour), y_of(p.event_f1));
    }
  }
  if (front.size() > 1) cv::polylines(img, front, false, {200, 80, 0}, 2, cv::LINE_AA);
  for (const auto& p : points) {
    if (!p.highlighted) continue;
    const cv::Point c{x_of(p.false_activations_per_hour), y_of(p.event_f1)};
    cv::circle(img, c, 7, {0, 0, 220}, 2, cv::LINE_AA);
    text(img, "chosen F1 " + num(p.event_f1, 3), {c.x + 10, c.y - 8}, 0.42, {0, 0, 220});
  }
  return img;
}

Status write_png(const cv::Mat& image, const std::string& path) {
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  try {
    if (!cv::imwrite(path, image)) return fail(path + ": cannot write PNG");
  } catch (const cv::Exception& e) {
    return fail(path + ": cannot write PNG (" + e.what() + ")");
  }
  return {};
}

Status write_eval_plots(const EvalReport& report, const GroundTruth& gt, const Predictions& preds,
                        const std::string& out_dir, const EvalOptions& options) {
  const fs::path dir = fs::path(out_dir) / "plots";
  for (const auto& v : report.videos) {
    if (v.error) continue;
    const VideoPrediction& pred = preds.at(v.video);
    // `workzone run` saves its effective config beside timeline.csv; draw the thresholds it really used.
    StateMachineConfig thresholds;
    const fs::path run_config = fs::path(pred.source).parent_path() / "config.yaml";
    std::error_code ec;
    if (!pred.source.empty() && fs::exists(run_config, ec)) {
      if (auto cfg = load_config(run_config.string())) thresholds = cfg->temporal.state_machine;
    }
    const cv::Mat img = plot_video_timeline(v.video, gt.at(v.video), pred, thresholds);
    const std::string stem = fs::path(v.video).stem().string();
    if (auto st = write_png(img, (dir / (stem + ".png")).string()); !st) return st;
  }
  return write_png(plot_tolerance_curve(report, options), (dir / "transition_tolerance.png").string());
}

}  // namespace workzone::eval
