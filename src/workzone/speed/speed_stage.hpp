#pragma once
// The speed stage of the per-frame loop: candidates from the frame's detections go to the SpeedReader;
// its readings, attached to this frame's candidates, feed the SignTracker, whose decisions drive the
// law-aware SpeedLimitTracker. Kept out of the runner so it is testable without a video.
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "workzone/core/types.hpp"
#include "workzone/output/timeline_writer.hpp"
#include "workzone/speed/sign_tracker.hpp"
#include "workzone/speed/speed_limit_state.hpp"
#include "workzone/speed/speed_reader.hpp"
#include "workzone/speed/text_regions.hpp"

namespace workzone {

struct SpeedStepOutput {
  SpeedColumns columns;                  // for this frame's timeline row and overlay
  std::vector<nlohmann::json> events;    // speed_limit, speed_sign and zone_cue events, for events.jsonl
  std::vector<nlohmann::json> readings;  // every OCR reading that arrived (diagnostics: speed_readings.jsonl)
};

/// Two readings of one sign in one frame (a candidate pass and the full-frame pass) give one vote. A reading
/// with a value beats one without (a full-frame pass that read only a digital sign's SPEED LIMIT legend had
/// displaced the sign's own "SPEED LIMIT 65" of that frame, and the lost vote left the value at 3 of 4
/// readings, short of the 80% rule). Two different values cancel: the vote keeps the first reading without
/// its value (a full-frame "SPEED LIMIT Lo", read as 10, had outvoted the sign's own "SPEED LIMIT 65" in the
/// same way), unless one ends the other: "5" and "25" are one reading that lost its first digit, and "25"
/// is the vote. Otherwise the more confident reading is the vote. A SPEED LIMIT legend or an advisory
/// phrase either reading saw stays with the vote.
struct FrameVote {
  SpeedText text;
  float confidence = 0.0F;
};
FrameVote frame_vote(const SpeedText& kept, float kept_confidence, const SpeedText& other,
                     float other_confidence);

class SpeedStage {
 public:
  SpeedStage(std::unique_ptr<SpeedReader> reader, const SpeedConfig& config);

  /// One processed frame. `zone` is the temporal core's state for this frame (a zone end clears limits).
  SpeedStepOutput step(const FramePerception& perception, const cv::Mat& native_frame, ZoneState zone);
  /// End of a finite input: waits for the readings still in the async worker and applies them to the last
  /// frame's candidates (no new frame is counted), so a sign read at the very end is not lost. Sync: only
  /// what is already there.
  SpeedStepOutput finish(ZoneState zone);

  int limits_confirmed() const { return limits_confirmed_; }
  std::int64_t readings() const { return readings_; }
  SpeedReader& reader() { return *reader_; }

 private:
  // Readings -> observations -> decisions -> events; `image` is this frame's (empty: late readings of the
  // last frame, from finish()).
  SpeedStepOutput consume(const std::vector<SpeedCandidate>& candidates, std::vector<SpeedReading> readings,
                          ZoneState zone, const cv::Mat& image);

  std::unique_ptr<SpeedReader> reader_;  // first: the tracker's rules depend on its mode
  SpeedConfig config_;
  TextRegionTracker regions_;
  // The last frame seen by step(), for finish().
  std::int64_t frame_ = -1;
  double time_sec_ = 0.0;
  std::vector<SpeedCandidate> candidates_;
  SignTracker tracker_;
  SpeedLimitTracker limits_;
  std::set<std::pair<int, int>> cues_emitted_;  // (track, cue) pairs already reported
  // Recent frames' candidates with their track ids (-1: none), so a reading that arrives frames later
  // (async) counts for the track its candidate was on, wherever the sign has moved since.
  struct TrackedCandidate {
    cv::Rect2f box;
    int track = -1;
    bool predicted = false;  // SpeedCandidate::predicted_for_track
  };
  std::map<std::int64_t, std::vector<TrackedCandidate>> candidate_tracks_;
  // Live: the frames given to a full-frame pass, so text it found is placed in the frame it was read in.
  std::map<std::int64_t, cv::Mat> full_pass_frames_;
  // Live: marks the candidates whose track would read as it did (SignTracker::worth_reading).
  void skip_unchanged(std::vector<SpeedCandidate>& candidates,
                      const std::vector<TrackedCandidate>& tracked) const;
  int limits_confirmed_ = 0;
  std::int64_t readings_ = 0;
};

/// The SpeedColumns of a speed state (empty fields where nothing is known).
SpeedColumns speed_columns(const SpeedLimitState& state);

}  // namespace workzone
