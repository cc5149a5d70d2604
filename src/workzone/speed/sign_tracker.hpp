#pragma once
// Temporal confirmation of sign readings: one track per physical sign, a decision per track.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/speed/speed_config.hpp"
#include "workzone/speed/speed_text.hpp"

namespace workzone {

enum class LimitSource { kStaticSign, kDigitalSign, kMessageBoard };
const char* to_string(LimitSource source);

/// A sign candidate in one frame (from the detector every frame), with a reading when OCR ran on it.
struct SignObservation {
  cv::Rect2f box;
  SignKind kind = SignKind::kStaticSign;
  std::optional<SpeedText> reading;
  float confidence = 0.0F;  // OCR confidence of the reading
  // Where the sign was a frame or two before (the detector's coasted box): it counts the frame for the
  // track it continues but neither moves it nor starts one.
  bool coasted = false;
  // A reading of an earlier frame's candidate (live sources: OCR runs behind the frame loop), for the track
  // that candidate was on: it counts only its reading, for that track if it still exists.
  std::optional<int> read_for_track = std::nullopt;
  // With read_for_track: the frame in which its track's motion predicted this box, the proposals having
  // missed the sign. Its reading counts that frame for the track when it saw the sign's text (a value or
  // SPEED LIMIT).
  std::optional<std::int64_t> predicted_in = std::nullopt;
  // With read_for_track: the frame the reading's crop is from, where `box` is the sign's box (a late
  // reading's own frame). Without it, the reading is of the frame it is observed in.
  std::optional<std::int64_t> read_in = std::nullopt;
  // A sign the full-frame pass found late: the earliest frame its text region was followed back to
  // (TextRegion::seen_since). The track it starts or continues has tracked the sign since then.
  std::optional<std::int64_t> seen_since = std::nullopt;
  // The reading is of a message-board crop in which the board's line reader found lit text lines, legible
  // or not (a crop with no LED layout reads "").
  bool board_lines = false;
};

/// A track's confirmed meaning, emitted once per track and class.
struct SignDecision {
  int track_id = 0;
  ReadingClass cls = ReadingClass::kNone;
  int value_mph = 0;
  std::string condition;
  LimitSource source = LimitSource::kStaticSign;
  double confidence = 0.0;  // agreement (static) or dominance (board)
  std::int64_t frame = 0;
  std::string reason;
  // Where the sign was last read with this value, and in which frame: the evidence for the decision. The
  // track's latest box can be another object's by then (a box beside the sign continued its track).
  cv::Rect2f box;
  std::int64_t box_frame = 0;
};

class SignTracker {
 public:
  explicit SignTracker(SpeedConfirmConfig config) : config_(config) {}

  /// Associates this frame's observations with tracks (greedy by IoU, then centre distance) and returns
  /// the decisions that became confirmed in this frame. `ids`, when given, receives each observation's track
  /// (-1 for a coasted box that continues none, or a late reading whose track has ended).
  /// `new_frame` false adds late readings to a frame already counted (the frame counts stay).
  std::vector<SignDecision> update(std::int64_t frame, const std::vector<SignObservation>& observations,
                                   std::vector<int>* ids = nullptr, bool new_frame = true);
  std::size_t track_count() const { return tracks_.size(); }
  struct SeenBox {
    cv::Rect2f box;
    std::int64_t frame = 0;
  };
  /// Where and when a track's sign was last seen (not by a late reading or a coasted box); nullopt for no
  /// such track.
  std::optional<SeenBox> last_seen(int track_id) const;
  /// Whether reading a track's sign again, now that its box is `box_height` px tall, can tell anything new:
  /// not when its last `empty_reads` readings or more found no text and its box has neither grown nor shrunk
  /// by `growth` since the last of them (its pixels are what they were), nor when its value is confirmed and
  /// it has not grown so since that reading. Unknown tracks are worth reading.
  bool worth_reading(int track_id, float box_height, int empty_reads, double growth) const;
  /// Where the signs of tracks the proposals have missed for 1 to `max_gap` frames should be in `frame`, by
  /// their motion: tracks seen in at least 3 frames (a motion estimate) that have read their sign's text (a
  /// value or SPEED LIMIT), can still confirm (fewer than max_silent_reads readings since) and have no
  /// decision yet.
  struct Prediction {
    int track_id = 0;
    cv::Rect2f box;
    SignKind kind = SignKind::kStaticSign;
  };
  std::vector<Prediction> predictions(std::int64_t frame, int max_gap) const;
  void clear() { tracks_.clear(); }

 private:
  struct Vote {
    int value = 0;
    ReadingClass cls = ReadingClass::kNone;
    std::string condition;
    float weight = 0.0F;
    float value_confidence = 0.0F;          // of the value's own characters (SpeedText::value_confidence)
    bool limit_phrase = false;              // the reading itself said SPEED LIMIT (not a bare numeral)
    SignKind read_as = SignKind::kUnknown;  // the kind of the crop it was read from
    cv::Rect2f box;                         // the crop's box, in the frame the crop is from
    std::int64_t frame = 0;
  };
  // Where a track's sign was in `frame`, and its image motion per frame (centre, and size as a factor): an
  // approached sign drifts outwards and grows quickly, so association compares detections with where the
  // sign should be now, not where it was.
  struct Motion {
    cv::Rect2f box;
    cv::Point2f velocity{0.0F, 0.0F};
    float growth = 1.0F;
    std::int64_t frame = 0;
  };
  struct Track {
    int id = 0;
    Motion motion;
    // The motion before the latest detections that continued the track only by the centre gate (no
    // overlap with where the sign should be): a misplaced box must not carry the track away from its sign.
    std::optional<Motion> before_weak;
    SignKind kind = SignKind::kStaticSign;
    std::int64_t last_frame = 0;
    std::vector<Vote> votes;
    bool limit_phrase = false;   // a board phase said SPEED LIMIT
    float phrase_weight = 0.0F;  // summed confidence of the readings that said SPEED LIMIT
    int digital_frames = 0;      // observations as a digital sign / as a message board
    int board_frames = 0;
    // Observations tall enough for the dark-panel test (kPanelTestMinHeight), by the kind they were seen as.
    std::array<int, kSignKinds> face_frames{};
    bool advisory_phrase = false;
    int silent_reads = 0;                 // readings since the last one with a value or SPEED LIMIT
    int empty_reads = 0;                  // readings since the last one that found any text at all
    float read_height = 0.0F;             // box height of the latest reading
    std::map<ReadingClass, int> decided;  // value already emitted per class
    // The sign's identity across tracks: a track started where another had just been seen is of the other's
    // family, and their readings are pooled when they agree (decide()).
    int family = 0;
    std::vector<std::int64_t> seen_frames;   // the frames the sign was seen in, ascending
    std::optional<std::int64_t> seen_since;  // SignObservation::seen_since, the earliest given
    int frames() const { return static_cast<int>(seen_frames.size()); }
  };
  // The frames a track has tracked its sign: those it was seen in, the gaps of up to coast_frames between
  // them, and those before its first that its text region was followed back through.
  int tracked_frames(const Track& t) const;
  void decide(std::size_t track, std::int64_t frame, std::vector<SignDecision>& out);
  // The sign type a confirmed limit is reported with: the track's kind, except that a digital track whose
  // sign looked printed in more of its boxes tall enough for the dark-panel test is a static sign.
  static LimitSource source_of(const Track& t);
  // Index of the track a new track for `box` (first seen in `frame`) continues the identity of: the nearest
  // one seen at most link_gap_frames before, within link_gate of its size.
  std::optional<std::size_t> predecessor(const cv::Rect2f& box, std::int64_t frame) const;
  bool alive(const Track& t, std::int64_t frame) const {
    return frame - t.last_frame <= config_.max_missed_frames;
  }
  static cv::Rect2f predicted(const Motion& m, std::int64_t frame);
  static std::map<int, int> value_counts(const std::vector<Vote>& votes);   // how often each value was read
  static std::optional<int> leading_value(const std::vector<Vote>& votes);  // the most read one

  SpeedConfirmConfig config_;
  std::vector<Track> tracks_;
  int next_id_ = 1;
};

}  // namespace workzone
