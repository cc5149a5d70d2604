#include "workzone/speed/text_regions.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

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
    // A new buffer every frame, never written again: the history shares it instead of copying it.
    cv::Mat g;
    if (bgr.channels() == 3)
      cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
    else
      g = bgr.clone();
    grey_ = std::move(g);
    grey_frame_ = frame;
  }
  return grey_;
}

bool TextRegionTracker::follow(TextRegion& r, const cv::Mat& g, std::int64_t frame) const {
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
        g.size());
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
    return false;
  }
  r.misses = 0;
  r.box = best_box;
  r.last_frame = frame;
  const cv::Rect px = to_int(best_box, g.size());
  if (px.width >= 4 && px.height >= 4) r.appearance = g(px).clone();
  return true;
}

bool TextRegionTracker::gone(const TextRegion& r, cv::Size size, std::int64_t frame) const {
  const float h = static_cast<float>(size.height), w = static_cast<float>(size.width);
  const bool off = r.box.x < 1.0F || r.box.y < 1.0F || r.box.x + r.box.width > w - 1.0F ||
                   r.box.y + r.box.height > h - 1.0F;
  return r.misses > config_.max_misses || off || r.box.height > config_.max_height_frac * h ||
         frame - r.created > config_.max_age_frames;
}

void TextRegionTracker::update(const cv::Mat& bgr, std::int64_t frame) {
  if (bgr.empty()) return;
  if (regions_.empty() && config_.history_frames == 0) return;
  const cv::Mat& g = grey(bgr, frame);
  if (config_.history_frames > 0) {
    history_.emplace_back(frame, g);
    while (static_cast<int>(history_.size()) > config_.history_frames) history_.pop_front();
  }
  for (auto& r : regions_)
    if (r.last_frame < frame) follow(r, g, frame);  // not when created in this frame
  std::erase_if(regions_, [&](const TextRegion& r) { return gone(r, g.size(), frame); });
}

std::optional<TextRegion> TextRegionTracker::add(const cv::Mat& bgr, std::int64_t frame,
                                                 const cv::Rect2f& text_box, SignKind kind, bool grow) {
  if (bgr.empty() || text_box.height < 2 || text_box.width < 2) return std::nullopt;
  const float m = grow ? static_cast<float>(config_.grow) * text_box.height : 0.0F;
  const cv::Rect2f grown(text_box.x - m, text_box.y - m, text_box.width + 2 * m, text_box.height + 2 * m);
  const cv::Rect px = to_int(grown, bgr.size());
  if (px.width < 8 || px.height < 8) return std::nullopt;
  TextRegion r;
  r.box = cv::Rect2f(px);
  r.kind = kind;
  r.created = frame;
  r.last_frame = frame;
  cv::cvtColor(bgr(px), r.appearance, cv::COLOR_BGR2GRAY);
  // The sign was there before its text was read (the full-frame pass runs every 10th frame, and finds a
  // small or glared sign late): followed back frame by frame while it matches.
  r.seen_since = frame;
  TextRegion back = r;
  for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
    const auto& [f, g] = *it;
    if (f >= frame) continue;
    // Under 10 px a template matches noise as well as a sign.
    if (f != r.seen_since - 1 || !follow(back, g, f) || gone(back, g.size(), f) || back.box.height < 10.0F)
      break;
    r.seen_since = f;
  }
  // Text of an earlier frame (a live full-frame pass reads a frame ~8 frames old) is followed through the
  // frames since, as if it had been added then, so the region holds the sign where it is now.
  for (const auto& [f, g] : history_) {
    if (f <= frame) continue;
    follow(r, g, f);
    if (gone(r, g.size(), f)) return std::nullopt;
  }
  if (!history_.empty() && r.last_frame < history_.back().first) return std::nullopt;  // lost on the way
  for (const auto& other : regions_)
    if (box_iou(other.box, r.box) > 0.2 ||
        (other.box & r.box).area() > 0.6F * std::min(other.box.area(), r.box.area()))
      return std::nullopt;  // already followed
  if (static_cast<int>(regions_.size()) >= config_.max_regions) {
    // Keep the freshest: drop the oldest region.
    regions_.erase(std::min_element(regions_.begin(), regions_.end(),
                                    [](const auto& a, const auto& b) { return a.created < b.created; }));
  }
  r.id = next_id_++;
  regions_.push_back(r);
  return r;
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
