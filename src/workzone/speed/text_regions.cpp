#include "workzone/speed/text_regions.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "workzone/core/types.hpp"

namespace workzone {
namespace {

cv::Rect to_int(const cv::Rect2f& r, cv::Size frame) {
  const cv::Rect i(cvRound(r.x), cvRound(r.y), cvRound(r.width), cvRound(r.height));
  return i & cv::Rect(0, 0, frame.width, frame.height);
}

}  // namespace

const cv::Mat& TextRegionTracker::grey(const cv::Mat& bgr, std::int64_t frame) {
  if (grey_frame_ != frame || grey_.size() != bgr.size()) {
    if (bgr.channels() == 3)
      cv::cvtColor(bgr, grey_, cv::COLOR_BGR2GRAY);
    else
      grey_ = bgr.clone();
    grey_frame_ = frame;
  }
  return grey_;
}

void TextRegionTracker::update(const cv::Mat& bgr, std::int64_t frame) {
  if (regions_.empty() || bgr.empty()) return;
  const cv::Mat& g = grey(bgr, frame);
  const cv::Size size = g.size();
  for (auto& r : regions_) {
    if (r.last_frame >= frame) continue;  // created in this frame
    double best = -1.0;
    cv::Rect2f best_box;
    // An approached sign grows by up to a few percent per frame at 30 fps and drifts outwards.
    for (const double s : {1.0, 1.03, 1.06, 1.1, 0.97}) {
      const int tw = std::max(4, cvRound(r.appearance.cols * s));
      const int th = std::max(4, cvRound(r.appearance.rows * s));
      const float mx = 0.5F * static_cast<float>(tw) + 10.0F, my = 0.5F * static_cast<float>(th) + 8.0F;
      const cv::Rect window = to_int(
          cv::Rect2f(r.box.x - mx, r.box.y - my, r.box.width + 2 * mx + static_cast<float>(tw) - r.box.width,
                     r.box.height + 2 * my + static_cast<float>(th) - r.box.height),
          size);
      if (window.width <= tw || window.height <= th) continue;
      cv::Mat templ;
      cv::resize(r.appearance, templ, cv::Size(tw, th), 0, 0, cv::INTER_LINEAR);
      cv::Mat score;
      cv::matchTemplate(g(window), templ, score, cv::TM_CCOEFF_NORMED);
      double hi = 0;
      cv::Point at;
      cv::minMaxLoc(score, nullptr, &hi, nullptr, &at);
      if (hi > best) {
        best = hi;
        best_box = cv::Rect2f(static_cast<float>(window.x + at.x), static_cast<float>(window.y + at.y),
                              static_cast<float>(tw), static_cast<float>(th));
      }
    }
    if (best < config_.min_match) {
      ++r.misses;
      continue;
    }
    r.misses = 0;
    r.box = best_box;
    r.last_frame = frame;
    const cv::Rect px = to_int(best_box, size);
    if (px.width >= 4 && px.height >= 4) r.appearance = g(px).clone();
  }
  const float h = static_cast<float>(size.height), w = static_cast<float>(size.width);
  std::erase_if(regions_, [&](const TextRegion& r) {
    const bool off = r.box.x < 1.0F || r.box.y < 1.0F || r.box.x + r.box.width > w - 1.0F ||
                     r.box.y + r.box.height > h - 1.0F;
    return r.misses > config_.max_misses || off || r.box.height > config_.max_height_frac * h ||
           frame - r.created > config_.max_age_frames;
  });
}

std::optional<cv::Rect2f> TextRegionTracker::add(const cv::Mat& bgr, std::int64_t frame,
                                                 const cv::Rect2f& text_box, SignKind kind, bool grow) {
  if (bgr.empty() || text_box.height < 2 || text_box.width < 2) return std::nullopt;
  const float m = grow ? static_cast<float>(config_.grow) * text_box.height : 0.0F;
  const cv::Rect2f grown(text_box.x - m, text_box.y - m, text_box.width + 2 * m, text_box.height + 2 * m);
  const cv::Rect px = to_int(grown, bgr.size());
  if (px.width < 8 || px.height < 8) return std::nullopt;
  const cv::Rect2f box(px);
  for (auto& r : regions_) {
    if (box_iou(r.box, box) > 0.2 || (r.box & box).area() > 0.6F * std::min(r.box.area(), box.area())) {
      return std::nullopt;  // already followed
    }
  }
  if (static_cast<int>(regions_.size()) >= config_.max_regions) {
    // Keep the freshest: drop the oldest region.
    regions_.erase(std::min_element(regions_.begin(), regions_.end(),
                                    [](const auto& a, const auto& b) { return a.created < b.created; }));
  }
  TextRegion r;
  r.id = next_id_++;
  r.box = box;
  r.kind = kind;
  r.created = frame;
  r.last_frame = frame;
  r.appearance = grey(bgr, frame)(px).clone();
  regions_.push_back(std::move(r));
  return box;
}

void TextRegionTracker::drop_holding(const std::vector<cv::Rect2f>& faces) {
  std::erase_if(regions_, [&](const TextRegion& r) {
    // A board's region is its dark face, and no sign stands in front of a board: a "sign" inside it is a
    // false box on its lit text. On a night board no LED-panel proposal finds (unseen degraded seed 791),
    // the cue detector's 18 x 24 px static sign on its MPH ended the board's region at frame 666, with 8
    // legible frames of its value phase left; kept, the region confirms the board's 25 at frame 670.
    if (r.kind == SignKind::kMessageBoard) return false;
    return std::any_of(faces.begin(), faces.end(), [&](const cv::Rect2f& f) {
      return f.area() < 0.5F * r.box.area() &&
             (r.box & f).area() >= static_cast<float>(config_.max_hold_frac) * f.area();
    });
  });
}

std::vector<const TextRegion*> TextRegionTracker::live(std::int64_t frame) const {
  std::vector<const TextRegion*> out;
  for (const auto& r : regions_)
    if (r.last_frame == frame) out.push_back(&r);
  return out;
}

}  // namespace workzone
