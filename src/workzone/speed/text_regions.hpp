#pragma once
// Text that no detector proposed, found by the low-rate full-frame pass, kept as a region of its own: the
// region follows the sign from frame to frame (normalised cross-correlation of the region's last
// appearance in a window around it, at a few scales, since an approached sign grows), so it becomes a
// candidate like a detection: read at the normal OCR rate and observed every frame by the SignTracker,
// which is what lets such a sign pass the 15-frame rule. A region is dropped when the match fails a few
// frames in a row, when it leaves the frame or when it grows past the size of a readable sign.
#include <cstdint>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/speed/speed_text.hpp"

namespace workzone {

struct TextRegion {
  int id = 0;
  cv::Rect2f box;  // native-frame pixels: the text group grown to about the sign face
  SignKind kind = SignKind::kStaticSign;
  std::int64_t created = 0;
  std::int64_t last_frame = 0;  // last frame the region was found
  int misses = 0;               // consecutive frames without a match
  cv::Mat appearance;           // grey pixels of `box` when last found
  // The earliest frame its text was followed back to when it was added (TextRegionTracker::add): its sign
  // was there, unproposed and unread, from then on.
  std::int64_t seen_since = 0;
};

struct TextRegionConfig {
  int max_regions = 4;
  double min_match = 0.55;  // TM_CCOEFF_NORMED of the best match; below it the frame is a miss
  int max_misses = 4;
  int max_age_frames = 300;       // a sign passes in a few seconds; older regions have drifted
  double max_height_frac = 0.45;  // of the frame height
  double grow = 0.35;             // text group -> region margin, as a fraction of the group's height
  // A region started on a distant sign assembly follows it at its own scale, and its box grows with the
  // scenery in it: one confirmed a right 65 on a 332 x 187 box around an R2-1 of 52 x 70 that was tracked
  // on its own from 20 px up (unseen static seed 723), so the limit's box did not locate the sign.
  double max_hold_frac = 0.8;
  // Frames kept (grey) so text read in an earlier frame can be followed to the current one, and back to the
  // frames before it was read (add). Live the full-frame pass's text is ~8 frames old when it arrives (a
  // 240 ms pass), or two passes when the worker was busy, and a region started at that box in the current
  // frame held whatever had come there: on a paced unseen drive one held scenery 60 px behind its sign and
  // confirmed the sign's 65 on a box matching no sign. Live or replayed, a sign the full-frame pass finds
  // late is followed back and still passes the 15-frame rule while legible: signs on the 6 glare drives
  // (unseen 811/815/816, dev 12/18/20) read 14/30 -> 20/30 replayed, none wrong, while the 30 unseen drives
  // and the fresh non-glare ones read the same signs at the same frames. 0 keeps no frames (and every frame
  // then skips its grey conversion when no region is followed).
  int history_frames = 30;
};

class TextRegionTracker {
 public:
  explicit TextRegionTracker(TextRegionConfig config = {}) : config_(config) {}

  /// Follows every region into this frame (call once per frame, before the regions are used).
  void update(const cv::Mat& bgr, std::int64_t frame);
  /// A new region around a text group `text_box` of `frame`, whose image `bgr` is (grown by `grow`; `grow`
  /// false: the box is already the sign face); returns it as of the latest frame updated, or nothing when
  /// the region would be degenerate, an existing region already covers it, or it was lost on the way from
  /// an earlier `frame` (followed through the history_frames kept). Its `seen_since` is the earliest of the
  /// consecutive frames kept before `frame` that it is followed back through.
  std::optional<TextRegion> add(const cv::Mat& bgr, std::int64_t frame, const cv::Rect2f& text_box,
                                SignKind kind, bool grow = true);
  /// Stops following every region that holds one of `faces` (a detected or proposed sign face, at least
  /// `config.max_hold_frac` of it inside the region) with room to spare (the face covers less than half the
  /// region): the face is read and tracked on its own, and the region around it is the face plus scenery.
  /// A message board's region is kept: it is the board's face, and a face inside it a false box on its text.
  void drop_holding(const std::vector<cv::Rect2f>& faces);
  const std::vector<TextRegion>& regions() const { return regions_; }
  /// Regions found in this frame (not coasting on a miss).
  std::vector<const TextRegion*> live(std::int64_t frame) const;

 private:
  // One frame's match of a region's appearance near its box; false (a miss) when none is good enough.
  bool follow(TextRegion& region, const cv::Mat& grey, std::int64_t frame) const;
  bool gone(const TextRegion& region, cv::Size frame_size, std::int64_t frame) const;

  TextRegionConfig config_;
  std::vector<TextRegion> regions_;
  std::deque<std::pair<std::int64_t, cv::Mat>> history_;  // (frame, grey), oldest first
  cv::Mat grey_;
  std::int64_t grey_frame_ = -1;
  int next_id_ = 1;
  const cv::Mat& grey(const cv::Mat& bgr, std::int64_t frame);
};

}  // namespace workzone
