#include "workzone/output/overlay.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>

#include <opencv2/imgproc.hpp>

extern char** environ;

namespace workzone {
namespace {

using Role = OverlayText::Role;

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kBoldFont = cv::FONT_HERSHEY_DUPLEX;
// Below this scale Hershey text is under ~7 px tall and unreadable: such a text is left out instead.
constexpr double kMinScale = 0.3;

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
const cv::Scalar kWhite{255, 255, 255};
const cv::Scalar kBlack{0, 0, 0};
const cv::Scalar kSignYellow{0, 210, 255};
const cv::Scalar kYoloGrey{170, 170, 170};
const cv::Scalar kLabelBackground{25, 25, 25};

// Hershey strokes reach a little past getTextSize's extent (round caps, anti-aliasing): these margins keep
// the drawn pixels inside the text's box (checked pixel by pixel in tests/output/overlay_test.cpp). Text
// without descenders (sign legends, numbers) needs no room below its baseline.
struct Extent {
  cv::Size size;        // of the box
  cv::Point to_origin;  // from the box's top-left to putText's origin
};

Extent extent_of(const std::string& s, int font, double scale, int thickness, int pad) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, font, scale, thickness, &base);
  const bool descender = s.find_first_of("gjpqy,;()[]{}|_@$Q") != std::string::npos;
  const int side = thickness / 2 + 1 + pad;
  const int top = thickness / 2 + 2 + pad;
  const int bottom = thickness / 2 + 3 + pad + (descender ? base : 0);
  return {{sz.width + 2 * side, sz.height + top + bottom}, {side, top + sz.height}};
}

cv::Size text_extent(const std::string& s, int font, double scale, int thickness, int pad) {
  return extent_of(s, font, scale, thickness, pad).size;
}

OverlayText make_text(std::string s, int font, double scale, int thickness, cv::Point top_left,
                      cv::Scalar colour, Role role, std::optional<cv::Scalar> background = std::nullopt,
                      int pad = 0) {
  const Extent e = extent_of(s, font, scale, thickness, pad);
  OverlayText t;
  t.text = std::move(s);
  t.box = {top_left, e.size};
  t.origin = top_left + e.to_origin;
  t.font = font;
  t.scale = scale;
  t.thickness = thickness;
  t.colour = colour;
  t.background = background;
  t.role = role;
  return t;
}

/// The largest scale (at most max_scale) at which the text's box fits `room`; nullopt below kMinScale.
std::optional<double> fit_scale(const std::string& s, int font, int thickness, cv::Size room,
                                double max_scale, int pad = 0) {
  const auto fits = [&](double scale) {
    const cv::Size e = text_extent(s, font, scale, thickness, pad);
    return e.width <= room.width && e.height <= room.height;
  };
  if (!fits(kMinScale)) return std::nullopt;
  if (fits(max_scale)) return max_scale;
  double lo = kMinScale, hi = max_scale;
  for (int i = 0; i < 14; ++i) {
    const double mid = 0.5 * (lo + hi);
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

/// The scale whose text is about `px` tall (cap height plus descender), for fixed-size small texts.
double scale_for_height(int font, int thickness, int px) {
  int base = 0;
  const cv::Size sz = cv::getTextSize("Hg", font, 1.0, thickness, &base);
  return std::max(kMinScale, px / static_cast<double>(sz.height + base));
}

/// A text fitted into `cell` and centred there; nothing when it cannot be read at that size.
std::optional<OverlayText> fitted_centred(const std::string& s, int font, int thickness, const cv::Rect& cell,
                                          cv::Scalar colour, Role role, double max_scale = 8.0) {
  const auto scale = fit_scale(s, font, thickness, cell.size(), max_scale);
  if (!scale) return std::nullopt;
  const cv::Size e = text_extent(s, font, *scale, thickness, 0);
  const cv::Point tl(cell.x + (cell.width - e.width) / 2, cell.y + (cell.height - e.height) / 2);
  return make_text(s, font, *scale, thickness, tl, colour, role);
}

struct PanelLine {
  std::string text;
  double weight;  // share of the panel's inner height
  int font;
  bool required = true;  // the panel is left out when this line cannot be read at its size
};

/// A sign-like panel: fill, an inset border, and lines stacked in rows of the inner area (each line fitted
/// into its own row, so the lines cannot overlap). Lines marked `required` must all fit, or nothing is
/// added and the result is false.
bool add_sign_panel(OverlayLayout& l, const cv::Rect& box, cv::Scalar fill,
                    const std::vector<PanelLine>& lines, Role role) {
  const int border = std::max(1, static_cast<int>(std::lround(box.width * 0.035)));
  const int inset = std::max(1, static_cast<int>(std::lround(box.width * 0.03)));
  const int in = inset + border + std::max(1, border / 2);
  const cv::Rect inner(box.x + in, box.y + in, box.width - 2 * in, box.height - 2 * in);
  if (inner.width <= 0 || inner.height <= 0) return false;
  double total = 0.0;
  for (const PanelLine& line : lines) total += line.weight;
  std::vector<OverlayText> texts;
  double y = inner.y;
  for (const PanelLine& line : lines) {
    const double h = inner.height * line.weight / total;
    const cv::Rect row(inner.x, static_cast<int>(std::lround(y)), inner.width,
                       static_cast<int>(std::lround(y + h)) - static_cast<int>(std::lround(y)));
    y += h;
    const int thickness =
        std::max(1, static_cast<int>(std::lround(row.height / (line.font == kBoldFont ? 14.0 : 18.0))));
    if (auto t = fitted_centred(line.text, line.font, thickness, row, kBlack, role))
      texts.push_back(*t);
    else if (line.required)
      return false;
  }
  l.panels.push_back({box, fill, kBlack, border, inset, 1.0});
  l.texts.insert(l.texts.end(), texts.begin(), texts.end());
  return true;
}

/// "WHEN WORKERS PRESENT" as two lines split at the space nearest its middle.
std::pair<std::string, std::string> split_in_two(const std::string& s) {
  std::size_t best = std::string::npos;
  for (std::size_t i = s.find(' '); i != std::string::npos; i = s.find(' ', i + 1)) {
    const auto off = [&](std::size_t k) {
      return std::abs(static_cast<long>(2 * k) - static_cast<long>(s.size()));
    };
    if (best == std::string::npos || off(i) < off(best)) best = i;
  }
  if (best == std::string::npos) return {s, ""};
  return {s.substr(0, best), s.substr(best + 1)};
}

bool overlaps_any(const cv::Rect& r, const std::vector<cv::Rect>& obstacles) {
  return std::any_of(obstacles.begin(), obstacles.end(),
                     [&](const cv::Rect& o) { return (r & o).area() > 0; });
}

std::string format_scores(const char* pattern, double a, double b, double c) {
  char buf[96];
  std::snprintf(buf, sizeof buf, pattern, a, b, c);
  return buf;
}

}  // namespace

std::string conditional_plaque_text(const std::string& conditional) {
  // "<mph> <condition>": the number is the plaque's own line; the condition becomes its words.
  const std::size_t space = conditional.find(' ');
  std::string words = space == std::string::npos ? conditional : conditional.substr(space + 1);
  std::replace(words.begin(), words.end(), '_', ' ');
  std::transform(words.begin(), words.end(), words.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
  if (words.rfind("WHEN ", 0) != 0 && !words.empty()) words = "WHEN " + words;
  return words;
}

OverlayLayout layout_overlay(cv::Size frame, const std::vector<Detection>& detections,
                             const TemporalOutput& row, const SpeedColumns& speed, const CueScorer& scorer,
                             const OverlayConfig& config) {
  OverlayLayout l;
  const int W = frame.width;
  const int H = frame.height;
  if (W < 16 || H < 16) return l;
  const int margin = std::max(2, H / 90);
  const int small_px = std::clamp(static_cast<int>(std::lround(H * 0.028)), 10, 26);

  // The banner: a full-width strip, the state on the left, the scores after it while they fit.
  const int banner_h = std::max(22, static_cast<int>(std::lround(H * 0.07)));
  l.banner = {0, 0, W, banner_h};
  l.panels.push_back({l.banner, state_colour(row.state), std::nullopt, 0, 0, 1.0});
  int x = margin;
  {
    const int thickness = std::max(1, banner_h / 14);
    const cv::Rect cell(x, 0, std::max(0, W / 2 - x), banner_h);
    if (auto scale = fit_scale(to_string(row.state), kBoldFont, thickness, cell.size(), 8.0)) {
      const cv::Size e = text_extent(to_string(row.state), kBoldFont, *scale, thickness, 0);
      l.texts.push_back(make_text(to_string(row.state), kBoldFont, *scale, thickness,
                                  {x, (banner_h - e.height) / 2}, kBlack, Role::kState));
      x += e.width + 3 * margin;
    }
  }
  {
    const int thickness = std::max(1, banner_h / 30);
    const cv::Size room(W - margin - x, banner_h - 2);
    const std::string variants[] = {
        format_scores("c_ema %.2f   c_yolo %.2f   t %.1f s", row.c_ema, row.c_yolo, row.time_sec),
        format_scores("ema %.2f  yolo %.2f  %.0fs", row.c_ema, row.c_yolo, row.time_sec),
        format_scores("ema %.2f", row.c_ema, 0, 0)};
    for (const std::string& s : variants) {
      auto scale = fit_scale(s, kFont, thickness, room, 8.0);
      if (!scale) continue;
      *scale = std::min(*scale, scale_for_height(kFont, thickness, static_cast<int>(banner_h * 0.5)));
      const cv::Size e = text_extent(s, kFont, *scale, thickness, 0);
      l.texts.push_back(
          make_text(s, kFont, *scale, thickness, {x, (banner_h - e.height) / 2}, kBlack, Role::kScores));
      break;
    }
  }

  // The plot band along the bottom.
  const int plot_h =
      std::min(H / 3, std::max(24, static_cast<int>(std::lround(H * config.plot_height_frac))));
  l.plot = {0, H - plot_h, W, plot_h};
  l.panels.push_back({l.plot, {20, 20, 20}, std::nullopt, 0, 0, 0.65});
  {
    const int thickness = 1;
    const double scale = scale_for_height(kFont, thickness, small_px);
    int lx = margin;
    const std::pair<std::string, cv::Scalar> legend[] = {{"c_yolo", kYoloGrey},
                                                         {"c_ema", kWhite},
                                                         {"approach", state_colour(ZoneState::kApproaching)},
                                                         {"entry", state_colour(ZoneState::kInside)},
                                                         {"exit", state_colour(ZoneState::kExiting)}};
    for (const auto& [s, colour] : legend) {
      const cv::Size e = text_extent(s, kFont, scale, thickness, 0);
      if (lx + e.width > W - margin || e.height > plot_h / 2) break;
      l.texts.push_back(make_text(s, kFont, scale, thickness, {lx, l.plot.y + 1}, colour, Role::kLegend));
      lx += e.width + 2 * margin;
    }
  }

  // The speed column, top left below the banner: the confirmed limit as an R2-1 (white, SPEED LIMIT and
  // the number; 24 x 30 in), then yellow plaques for an announced (AHEAD) or advisory value, and a white one
  // for a conditional limit. What does not fit above the plot is left out, last item first.
  {
    struct Item {
      cv::Scalar fill;
      std::vector<PanelLine> lines;
      double height;  // in sign heights
    };
    std::vector<Item> items;
    if (speed.speed_limit_mph)
      // On the smallest frames the legend may not fit; the number always does.
      items.push_back({kWhite,
                       {{"SPEED", 0.23, kFont, false},
                        {"LIMIT", 0.23, kFont, false},
                        {std::to_string(*speed.speed_limit_mph), 0.54, kBoldFont}},
                       1.0});
    if (speed.pending_limit_mph)
      items.push_back({kSignYellow,
                       {{"AHEAD", 0.35, kFont}, {std::to_string(*speed.pending_limit_mph), 0.65, kBoldFont}},
                       0.5});
    if (speed.advisory_mph)
      items.push_back(
          {kSignYellow,
           {{"ADVISORY", 0.35, kFont}, {std::to_string(*speed.advisory_mph) + " MPH", 0.65, kBoldFont}},
           0.5});
    if (!speed.conditional.empty()) {
      const std::string value = speed.conditional.substr(0, speed.conditional.find(' '));
      const auto [first, second] = split_in_two(conditional_plaque_text(speed.conditional));
      items.push_back(
          {kWhite, {{value, 0.46, kBoldFont}, {first, 0.27, kFont}, {second, 0.27, kFont}}, 0.62});
    }
    const int top = banner_h + margin;
    const int bottom = l.plot.y - margin;
    int sign_h = std::max(config.min_sign_px, static_cast<int>(std::lround(H * config.sign_height_frac)));
    sign_h = std::min(sign_h, static_cast<int>((W - 2 * margin) / 0.8));
    const auto column_height = [&](std::size_t n, int h) {
      double total = 0.0;
      for (std::size_t i = 0; i < n; ++i) total += items[i].height * h;
      return static_cast<int>(std::lround(total)) + static_cast<int>(n > 0 ? n - 1 : 0) * margin;
    };
    std::size_t n = items.size();
    while (n > 1 && column_height(n, sign_h) > bottom - top) --n;
    if (n == 1 && column_height(1, sign_h) > bottom - top)
      sign_h = static_cast<int>((bottom - top) / items[0].height);
    if (n > 0 && items[0].height * sign_h >= 16) {
      const int sign_w = static_cast<int>(std::lround(sign_h * 0.8));
      int y = top;
      for (std::size_t i = 0; i < n; ++i) {
        const int h = static_cast<int>(std::lround(items[i].height * sign_h));
        if (add_sign_panel(l, {margin, y, sign_w, h}, items[i].fill, items[i].lines,
                           i == 0 && speed.speed_limit_mph ? Role::kSign : Role::kPlaque))
          y += h + margin;
      }
      if (y > top) l.sign_column = {margin, top, sign_w, y - margin - top};
    }
  }

  // Boxes on every detection c_yolo counts; one label per group, most confident group first, on its best
  // detection where the label covers no other text and no panel (else on its next best, or none).
  struct Group {
    int index = -1;
    std::vector<const Detection*> members;
  };
  std::vector<Group> groups(scorer.config().groups.size());
  const int box_thickness = std::max(1, static_cast<int>(std::lround(H / 270.0)));
  const cv::Rect frame_rect(0, 0, W, H);
  for (const Detection& d : detections) {
    const int g = scorer.group_of(d.class_name);
    if (g < 0 || !(d.score > 0.0F)) continue;  // a zero score (a rejected proposal) adds nothing to c_yolo
    const cv::Rect b = cv::Rect(d.box) & frame_rect;
    if (b.area() <= 0) continue;
    l.boxes.push_back({b, kGroupColours[g % 5], d.coasted ? 1 : box_thickness});
    groups[static_cast<std::size_t>(g)].index = g;
    groups[static_cast<std::size_t>(g)].members.push_back(&d);
  }
  std::erase_if(groups, [](const Group& g) { return g.members.empty(); });
  for (Group& g : groups)
    std::stable_sort(g.members.begin(), g.members.end(),
                     [](const Detection* a, const Detection* b) { return a->score > b->score; });
  std::stable_sort(groups.begin(), groups.end(),
                   [](const Group& a, const Group& b) { return a.members[0]->score > b.members[0]->score; });
  std::vector<cv::Rect> obstacles = {l.banner, l.plot};
  if (!l.sign_column.empty()) obstacles.push_back(l.sign_column);
  for (const OverlayText& t : l.texts) obstacles.push_back(t.box);
  const double label_scale = scale_for_height(kFont, 1, small_px);
  const int pad = 1;
  int labels = 0;
  for (const Group& g : groups) {
    if (labels >= config.max_labels) break;
    bool placed = false;
    for (std::size_t m = 0; m < std::min<std::size_t>(g.members.size(), 5) && !placed; ++m) {
      const Detection& d = *g.members[m];
      char buf[128];
      if (g.members.size() > 1)
        std::snprintf(buf, sizeof buf, "%s %.2f +%zu", d.class_name.c_str(), d.score, g.members.size() - 1);
      else
        std::snprintf(buf, sizeof buf, "%s %.2f", d.class_name.c_str(), d.score);
      const cv::Size e = text_extent(buf, kFont, label_scale, 1, pad);
      if (e.width > W || e.height > H) break;
      const cv::Rect b = cv::Rect(d.box) & frame_rect;
      const cv::Point candidates[] = {{b.x, b.y - e.height},
                                      {b.x, b.br().y},
                                      {b.br().x - e.width, b.y - e.height},
                                      {b.br().x - e.width, b.br().y},
                                      {b.x, b.y},
                                      {b.br().x, b.y},
                                      {b.x - e.width, b.y}};
      for (cv::Point p : candidates) {
        p.x = std::clamp(p.x, 0, W - e.width);
        p.y = std::clamp(p.y, 0, H - e.height);
        const cv::Rect r(p, e);
        if (overlaps_any(r, obstacles)) continue;
        l.texts.push_back(make_text(buf, kFont, label_scale, 1, p, kGroupColours[g.index % 5], Role::kLabel,
                                    kLabelBackground, pad));
        obstacles.push_back(r);
        ++labels;
        placed = true;
        break;
      }
    }
  }
  return l;
}

void draw_layout(cv::Mat& canvas, const OverlayLayout& layout) {
  for (const OverlayBox& b : layout.boxes) cv::rectangle(canvas, b.box, b.colour, b.thickness);
  for (const OverlayPanel& p : layout.panels) {
    const cv::Rect r = p.box & cv::Rect(0, 0, canvas.cols, canvas.rows);
    if (r.empty()) continue;
    if (p.alpha < 1.0) {
      cv::Mat roi = canvas(r);
      cv::Mat shade(roi.size(), roi.type(), p.fill);
      cv::addWeighted(roi, 1.0 - p.alpha, shade, p.alpha, 0, roi);
    } else {
      cv::rectangle(canvas, r, p.fill, cv::FILLED);
    }
    if (p.border && p.border_px > 0) {
      const int inset = p.border_inset;
      const int half = p.border_px / 2;
      const cv::Rect b(r.x + inset + half, r.y + inset + half, r.width - 2 * (inset + half) - 1,
                       r.height - 2 * (inset + half) - 1);
      if (b.width > 0 && b.height > 0) cv::rectangle(canvas, b, *p.border, p.border_px);
    }
  }
  for (const OverlayText& t : layout.texts) {
    if (t.background) cv::rectangle(canvas, t.box, *t.background, cv::FILLED);
    cv::putText(canvas, t.text, t.origin, t.font, t.scale, t.colour, t.thickness, cv::LINE_AA);
  }
}

cv::Mat OverlayRenderer::render(const cv::Mat& frame, const std::vector<Detection>& detections,
                                const TemporalOutput& row, const SpeedColumns& speed) {
  cv::Mat canvas = frame.clone();
  history_.push_back({row.time_sec, row.c_yolo, row.c_ema});
  while (!history_.empty() && history_.front().t < row.time_sec - config_.plot_window_s) history_.pop_front();
  OverlayLayout layout = layout_overlay(canvas.size(), detections, row, speed, scorer_, config_);
  // Texts last, so the plot's lines never cross its legend.
  std::vector<OverlayText> texts = std::move(layout.texts);
  layout.texts.clear();
  draw_layout(canvas, layout);
  if (!layout.plot.empty()) draw_plot(canvas, layout.plot, row.time_sec);
  layout.panels.clear();
  layout.boxes.clear();
  layout.texts = std::move(texts);
  draw_layout(canvas, layout);
  return canvas;
}

void OverlayRenderer::draw_plot(cv::Mat& canvas, const cv::Rect& area, double now) {
  const int legend_h = std::clamp(static_cast<int>(std::lround(canvas.rows * 0.028)), 10, 26) + 6;
  const int top = area.y + std::min(legend_h, area.height / 2);
  const int bottom = area.br().y - 3;
  const auto y_of = [&](double v) {
    return static_cast<int>(std::lround(bottom - std::clamp(v, 0.0, 1.0) * (bottom - top)));
  };
  const auto x_of = [&](double t) {
    return static_cast<int>((1.0 - (now - t) / config_.plot_window_s) * (area.width - 1)) + area.x;
  };
  const std::pair<double, cv::Scalar> lines[] = {
      {thresholds_.approach_threshold, state_colour(ZoneState::kApproaching)},
      {thresholds_.entry_threshold, state_colour(ZoneState::kInside)},
      {thresholds_.exit_threshold, state_colour(ZoneState::kExiting)}};
  for (const auto& [v, colour] : lines) {
    for (int x = area.x; x < area.br().x; x += 12)
      cv::line(canvas, {x, y_of(v)}, {std::min(x + 6, area.br().x - 1), y_of(v)}, colour, 1);
  }
  const int thick = std::max(1, canvas.rows / 360);
  for (std::size_t i = 1; i < history_.size(); ++i) {
    const auto& a = history_[i - 1];
    const auto& b = history_[i];
    cv::line(canvas, {x_of(a.t), y_of(a.c_yolo)}, {x_of(b.t), y_of(b.c_yolo)}, kYoloGrey, thick, cv::LINE_AA);
    cv::line(canvas, {x_of(a.t), y_of(a.c_ema)}, {x_of(b.t), y_of(b.c_ema)}, kWhite, thick + 1, cv::LINE_AA);
  }
}

// --- the video writer ------------------------------------------------------------------------------------

OverlayVideoWriter::~OverlayVideoWriter() { (void)close(); }

Status OverlayVideoWriter::open(cv::Size size) {
  size_ = size;
  if (auto st = open_ffmpeg(size); st) {
    encoder_ = "ffmpeg (libx264)";
    return {};
  }
  // No ffmpeg program: OpenCV's FFmpeg backend still writes H.264, with the index at the end.
  fallback_.open(path_, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps_, size);
  if (fallback_.isOpened()) {
    encoder_ = "OpenCV (H.264)";
    return {};
  }
  fallback_.open(path_, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps_, size);
  if (fallback_.isOpened()) {
    encoder_ = "OpenCV (MPEG-4 Part 2, not playable in browsers)";
    return {};
  }
  return fail(path_ +
              ": cannot open overlay video for writing (no ffmpeg program, and OpenCV cannot either)");
}

Status OverlayVideoWriter::open_ffmpeg(cv::Size size) {
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    return fail(std::string("socketpair: ") + std::strerror(errno));
  char log_name[] = "/tmp/workzone-ffmpeg-XXXXXX";
  log_fd_ = ::mkostemp(log_name, O_CLOEXEC);
  if (log_fd_ >= 0) ::unlink(log_name);

  char fps[32], dims[32];
  std::snprintf(fps, sizeof fps, "%.6g", fps_);
  std::snprintf(dims, sizeof dims, "%dx%d", size.width, size.height);
  // yuv420p (what browsers decode) needs even dimensions; faststart puts the index first so playback
  // starts before the whole file has loaded.
  const std::vector<std::string> args = {"ffmpeg",
                                         "-hide_banner",
                                         "-loglevel",
                                         "error",
                                         "-f",
                                         "rawvideo",
                                         "-pix_fmt",
                                         "bgr24",
                                         "-video_size",
                                         dims,
                                         "-framerate",
                                         fps,
                                         "-i",
                                         "pipe:0",
                                         "-an",
                                         "-vf",
                                         "crop=trunc(iw/2)*2:trunc(ih/2)*2",
                                         "-c:v",
                                         "libx264",
                                         "-preset",
                                         "veryfast",
                                         "-crf",
                                         "26",
                                         "-threads",
                                         "2",
                                         "-pix_fmt",
                                         "yuv420p",
                                         "-movflags",
                                         "+faststart",
                                         "-f",
                                         "mp4",
                                         "-y",
                                         path_};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, sv[1], 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  if (log_fd_ >= 0)
    posix_spawn_file_actions_adddup2(&actions, log_fd_, 2);
  else
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Its own process group: the terminal's Ctrl-C reaches workzone only, which then closes the video.
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  posix_spawnattr_setpgroup(&attr, 0);
  sigset_t none, defaults;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  sigemptyset(&defaults);
  for (int s : {SIGPIPE, SIGINT, SIGTERM, SIGHUP}) sigaddset(&defaults, s);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  const int rc = ::posix_spawnp(&pid_, "ffmpeg", &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(sv[1]);
  if (rc != 0) {
    pid_ = -1;
    ::close(sv[0]);
    if (log_fd_ >= 0) ::close(log_fd_);
    log_fd_ = -1;
    return fail(std::string("ffmpeg: ") + std::strerror(rc));
  }
  fd_ = sv[0];
  return {};
}

std::string OverlayVideoWriter::ffmpeg_log() const {
  if (log_fd_ < 0) return {};
  std::string text(4096, '\0');
  const ssize_t n = ::pread(log_fd_, text.data(), text.size(), 0);
  text.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

Status OverlayVideoWriter::write(const cv::Mat& frame) {
  if (closed_) return fail(path_ + ": overlay video already closed");
  if (frame.empty()) return {};
  if (fd_ < 0 && !fallback_.isOpened()) {
    if (auto st = open(frame.size()); !st) return st;
  }
  const cv::Mat* f = &frame;
  if (frame.size() != size_ || frame.type() != CV_8UC3 || !frame.isContinuous()) {
    cv::Mat bgr = frame;
    if (frame.channels() == 1) cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
    if (frame.channels() == 4) cv::cvtColor(frame, bgr, cv::COLOR_BGRA2BGR);
    cv::resize(bgr, resized_, size_);
    f = &resized_;
  }
  if (fallback_.isOpened()) {
    fallback_.write(*f);
    return {};
  }
  const auto* data = f->ptr<const char>();
  std::size_t left = f->total() * f->elemSize();
  while (left > 0) {
    const ssize_t n = ::send(fd_, data, left, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = n < 0 ? std::strerror(errno) : "no progress";
      const std::string log = ffmpeg_log();
      (void)close();
      return fail(path_ + ": the ffmpeg encoder stopped (" + why + ")" + (log.empty() ? "" : ": " + log));
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  return {};
}

Status OverlayVideoWriter::close() {
  if (closed_) return {};
  closed_ = true;
  if (fallback_.isOpened()) {
    fallback_.release();
    return {};
  }
  if (pid_ < 0) return {};
  ::close(fd_);  // end of input: ffmpeg finishes the file
  fd_ = -1;
  int status = 0;
  pid_t r = -1;
  do {
    r = ::waitpid(pid_, &status, 0);
  } while (r < 0 && errno == EINTR);
  pid_ = -1;
  const std::string log = ffmpeg_log();
  if (log_fd_ >= 0) ::close(log_fd_);
  log_fd_ = -1;
  if (r < 0) return fail(path_ + ": lost the ffmpeg encoder: " + std::strerror(errno));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return fail(path_ + ": ffmpeg could not finish the overlay video" + (log.empty() ? "" : ": " + log));
  return {};
}

}  // namespace workzone
