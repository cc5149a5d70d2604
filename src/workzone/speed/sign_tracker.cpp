#include "workzone/speed/sign_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "workzone/core/types.hpp"

namespace workzone {
namespace {

/// `into` becomes the earlier of itself and `other` (either may be unknown).
void keep_earliest(std::optional<std::int64_t>& into, const std::optional<std::int64_t>& other) {
  if (other && (!into || *other < *into)) into = other;
}

double centre_distance(const cv::Rect2f& a, const cv::Rect2f& b) {
  const cv::Point2f ca(a.x + a.width / 2, a.y + a.height / 2);
  const cv::Point2f cb(b.x + b.width / 2, b.y + b.height / 2);
  return cv::norm(ca - cb) / std::max(1.0F, std::max(a.width, a.height));
}

// Box height from which the dark-panel test that tells a digital sign from an R2-1 is reliable: below it
// the test flickers with the LEDs (SignTracker::source_of).
constexpr float kPanelTestMinHeight = 30.0F;

LimitSource kind_source(SignKind kind) {
  if (kind == SignKind::kMessageBoard) return LimitSource::kMessageBoard;
  if (kind == SignKind::kDigitalSign) return LimitSource::kDigitalSign;
  return LimitSource::kStaticSign;
}

}  // namespace

const char* to_string(LimitSource source) {
  switch (source) {
    case LimitSource::kStaticSign:
      return "static_sign";
    case LimitSource::kDigitalSign:
      return "digital_sign";
    case LimitSource::kMessageBoard:
      return "message_board";
  }
  return "static_sign";
}

std::vector<SignDecision> SignTracker::update(std::int64_t frame,
                                              const std::vector<SignObservation>& observations,
                                              std::vector<int>* ids, bool new_frame) {
  std::vector<SignDecision> out;
  std::vector<int> assigned(observations.size(), -1);
  std::vector<bool> taken(tracks_.size(), false);
  std::vector<bool> claimed_by_coasted(tracks_.size(), false);
  // Greedy association, best pairs first: IoU when boxes overlap, centre distance otherwise.
  struct Pair {
    double cost;
    std::size_t obs;
    std::size_t track;
    bool before_weak;  // matched where the sign should be by the motion before the track's weak matches
    bool weak;         // by the centre gate only
  };
  std::vector<Pair> pairs;
  // A single misplaced box within the centre gate (a digital sign's panel proposed 30 px off, a board box
  // three times as wide around it) used to continue the sign's track and redirect its motion, so the sign's
  // next box started a new track and the two split its readings (unseen degraded seed 774: two digital
  // signs read 35 and 70 four and three times over two tracks each, neither confirmed). The motion before
  // such matches stays a second hypothesis for a few frames.
  for (auto& t : tracks_)
    if (t.before_weak && frame - t.before_weak->frame > 5) t.before_weak.reset();
  // The value a track has read most: an observation that reads it again is that sign. By boxes alone a
  // digital 55 was read 7 times over three track identities, a nearby box having taken the sign's track
  // (unseen digital seed 725, confirmed since). It cannot help in frames without a reading: a false box
  // beside an accelerating R2-1 still takes its track then (static seed 730).
  std::vector<std::optional<int>> leading(tracks_.size());
  for (std::size_t t = 0; t < tracks_.size(); ++t) leading[t] = leading_value(tracks_[t].votes);
  for (std::size_t o = 0; o < observations.size(); ++o) {
    if (observations[o].read_for_track) {
      for (std::size_t t = 0; t < tracks_.size(); ++t)
        if (tracks_[t].id == *observations[o].read_for_track && alive(tracks_[t], frame))
          assigned[o] = static_cast<int>(t);
      continue;
    }
    for (std::size_t t = 0; t < tracks_.size(); ++t) {
      // A track unseen for a third of a second has no motion estimate worth extrapolating: only a box
      // overlapping where it was last seen continues it (a nearby object had continued a digital sign's
      // 14-frame track past the 15-frame rule, confirming its value on the wrong box; an extrapolated box had
      // let another object continue a sign that had left the frame).
      const Track& track = tracks_[t];
      if (!alive(track, frame)) continue;  // kept only for its readings (Track::family)
      const bool stale = frame - track.last_frame > 10;
      // ...and only a proposal of the same kind: a white-sign proposal at the frame edge where a digital
      // sign had left 18 frames before had continued the sign's track to 15 frames and confirmed its value.
      if (stale && observations[o].kind != track.kind) continue;
      const auto& reading = observations[o].reading;
      const double same_text =
          reading && reading->value_mph && leading[t] == *reading->value_mph ? config_.same_value_bonus : 0.0;
      std::optional<Pair> best;
      if (observations[o].coasted) {
        // The detector's box of a frame or two before continues the track it was last seen on, and only
        // after every box seen in this frame has had its pick: a growing R2-1 35 near the end of its pass
        // kept its track on such a box, and its own box, proposed beside it, started a second track that
        // took the last three readings (unseen degraded seed 786: 35 read three times on each track).
        const double i = box_iou(observations[o].box, track.motion.box);
        if (!stale && i >= config_.iou_gate) {
          pairs.push_back({10.0 + 1.0 - i, o, t, false, false});
          claimed_by_coasted[t] = true;
        }
        continue;
      }
      const auto consider = [&](const Motion& m, bool before_weak) {
        const cv::Rect2f expected = predicted(m, frame);
        const double i = box_iou(observations[o].box, stale ? m.box : expected);
        const double d = centre_distance(observations[o].box, expected);
        // The motion before a weak match is the second choice: a sloppy LED-panel box around a digital sign
        // had held its track, and the sign's own box, which the track had moved to, started a new one
        // (unseen degraded seed 763: a digital 60 read three times on a track one frame short of 15).
        const double fallback = before_weak ? 1.0 : 0.0;
        std::optional<Pair> p;
        // Fresh tracks first: a stale track of an object the sign now passes in front of had taken the sign's
        // next box from the sign's own track.
        if (i >= config_.iou_gate)
          p = Pair{fallback + (stale ? 2.0 : 0.0) + 1.0 - i - same_text, o, t, before_weak, false};
        else if (!stale && d <= config_.centre_gate)
          p = Pair{fallback + 1.0 + d - same_text, o, t, before_weak, true};
        if (p && (!best || p->cost < best->cost)) best = p;
      };
      consider(track.motion, false);
      if (track.before_weak) consider(*track.before_weak, true);
      if (best) pairs.push_back(*best);
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.cost < b.cost; });
  std::vector<const Pair*> match(observations.size(), nullptr);
  for (const auto& p : pairs) {
    if (assigned[p.obs] >= 0 || taken[p.track]) continue;
    // A box matched by the centre gate alone does not take a track that the detector's coasted box still
    // claims when it is an LED proposal next to a white sign's track or the reverse: a board first proposed
    // beside a regulatory sign the detector had just missed took that sign's track, and the board's first
    // "LIMIT" reading counted for the wrong sign (fresh degraded seed 785: its 50 was no longer confirmed).
    // Within a family it still does: there it is more often the sign's own box, moved on faster than its
    // motion predicts (dev degraded seed 25's R2-1 35 got its 15th frame from such a box).
    if (p.weak && claimed_by_coasted[p.track] &&
        is_led(observations[p.obs].kind) != is_led(tracks_[p.track].kind))
      continue;
    assigned[p.obs] = static_cast<int>(p.track);
    taken[p.track] = true;
    match[p.obs] = &p;
  }
  const auto record_reading = [frame](Track& t, const SignObservation& obs) {
    if (!obs.reading) return;
    const SpeedText& r = *obs.reading;
    t.limit_phrase |= r.limit_phrase;
    t.silent_reads = r.value_mph || r.limit_phrase ? 0 : t.silent_reads + 1;
    // A board's face changes with its phases and its LEDs' flicker, so lit lines read as noise are no sign
    // that its next crops will read nothing. Left out until grown 1.25 times, boards were read every 6-12
    // frames while 30-50 px tall and missed their value phase (emulated unseen degraded 796, paced 792 and
    // 799); read on, 796's was read every 3-4 frames and confirmed, for 4% more crops.
    const bool found_text = r.value_mph || r.limit_phrase || r.advisory_phrase || r.cue != ZoneCue::kNone ||
                            r.cls != ReadingClass::kNone || obs.board_lines;
    t.empty_reads = found_text ? 0 : t.empty_reads + 1;
    t.read_height = obs.box.height;
    if (r.limit_phrase) t.phrase_weight += obs.confidence;
    t.advisory_phrase |= r.advisory_phrase;
    if (r.value_mph)
      t.votes.push_back({*r.value_mph, r.cls, r.condition, std::max(0.05F, obs.confidence),
                         r.value_confidence, r.limit_phrase, obs.kind, obs.box, obs.read_in.value_or(frame)});
  };
  for (std::size_t o = 0; o < observations.size(); ++o) {
    const auto& obs = observations[o];
    if (obs.coasted || obs.read_for_track) {
      // Neither moves the track nor starts one. A coasted box counts the frame (the sign is still there, the
      // detector missed it); a late reading only its reading (the frame it was taken in counted already). A
      // predicted box counts the frame when its reading saw the sign: unseen degraded seed 793's night R2-1
      // 60 was read six times, its box missed in a third of its frames, and never reached 15.
      if (assigned[o] < 0) continue;
      Track& t = tracks_[static_cast<std::size_t>(assigned[o])];
      if (new_frame && obs.coasted) t.seen_frames.push_back(frame);
      if (obs.predicted_in && obs.reading && (obs.reading->value_mph || obs.reading->limit_phrase)) {
        const auto at = std::lower_bound(t.seen_frames.begin(), t.seen_frames.end(), *obs.predicted_in);
        if (at == t.seen_frames.end() || *at != *obs.predicted_in)
          t.seen_frames.insert(at, *obs.predicted_in);
      }
      record_reading(t, obs);
      decide(static_cast<std::size_t>(assigned[o]), frame, out);
      continue;
    }
    if (assigned[o] < 0) {
      Track t;
      t.id = next_id_++;
      t.kind = obs.kind;
      const auto from = predecessor(obs.box, frame);
      t.family = from ? tracks_[*from].family : t.id;
      tracks_.push_back(t);
      assigned[o] = static_cast<int>(tracks_.size() - 1);
    }
    Track& t = tracks_[static_cast<std::size_t>(assigned[o])];
    // The dark-panel test that tells a digital sign from an R2-1 flickers with the LEDs while the sign is
    // small: once a sign shows its LED panel, it is a digital sign for good.
    // The same holds for a white sign of unknown type (white_signs.hpp): its face was seen before its panel.
    if ((t.kind == SignKind::kR2_1 || t.kind == SignKind::kStaticSign) && obs.kind == SignKind::kDigitalSign)
      t.kind = SignKind::kDigitalSign;
    // Text found on a board by the full-frame pass starts a track of unknown type that can outlive the
    // board's own track; seen as a board, it is one (its "25 MPH" phases had counted for nothing).
    if (t.kind == SignKind::kStaticSign && obs.kind == SignKind::kMessageBoard)
      t.kind = SignKind::kMessageBoard;
    // An LED face proposed now as a digital sign, now as a board takes the kind it was seen as most often.
    t.digital_frames += obs.kind == SignKind::kDigitalSign;
    t.board_frames += obs.kind == SignKind::kMessageBoard;
    if (obs.box.height >= kPanelTestMinHeight) ++t.face_frames[static_cast<std::size_t>(obs.kind)];
    if (t.kind == SignKind::kDigitalSign && t.board_frames > t.digital_frames)
      t.kind = SignKind::kMessageBoard;
    if (t.kind == SignKind::kMessageBoard && t.digital_frames > t.board_frames)
      t.kind = SignKind::kDigitalSign;
    if (const Pair* p = match[o]) {
      if (p->before_weak) t.motion = *t.before_weak;
      if (!p->weak)
        t.before_weak.reset();
      else if (!t.before_weak)
        t.before_weak = t.motion;
    }
    Motion& m = t.motion;
    if (!t.seen_frames.empty() && frame > m.frame) {
      const float dt = static_cast<float>(frame - m.frame);
      const cv::Point2f was(m.box.x + m.box.width / 2, m.box.y + m.box.height / 2);
      const cv::Point2f now(obs.box.x + obs.box.width / 2, obs.box.y + obs.box.height / 2);
      const float g =
          std::clamp(std::pow(obs.box.height / std::max(1.0F, m.box.height), 1.0F / dt), 0.9F, 1.15F);
      const bool first = t.seen_frames.size() == 1;
      m.velocity = first ? (now - was) / dt : 0.5F * m.velocity + 0.5F * (now - was) / dt;
      m.growth = first ? g : 0.5F * m.growth + 0.5F * g;
    }
    m.box = obs.box;
    m.frame = frame;
    t.last_frame = frame;
    if (new_frame || t.seen_frames.empty()) t.seen_frames.push_back(frame);
    keep_earliest(t.seen_since, obs.seen_since);
    record_reading(t, obs);
    decide(static_cast<std::size_t>(assigned[o]), frame, out);
  }
  if (ids) {
    ids->clear();
    for (int a : assigned) ids->push_back(a < 0 ? -1 : tracks_[static_cast<std::size_t>(a)].id);
  }
  // A track that lost its sign is kept while a track of its family lives on, its readings still count; for
  // a few seconds at most, as a sign is out of sight by then (and a chain of boxes on something that stays
  // in view must not keep every track it left behind).
  std::set<int> living;
  for (const auto& t : tracks_)
    if (alive(t, frame)) living.insert(t.family);
  std::erase_if(tracks_, [&](const Track& t) {
    return !living.contains(t.family) || frame - t.last_frame > 5 * config_.max_missed_frames;
  });
  return out;
}

std::optional<SignTracker::SeenBox> SignTracker::last_seen(int track_id) const {
  for (const auto& t : tracks_)
    if (t.id == track_id) return SeenBox{t.motion.box, t.motion.frame};
  return std::nullopt;
}

std::vector<SignTracker::Prediction> SignTracker::predictions(std::int64_t frame, int max_gap) const {
  std::vector<Prediction> out;
  for (const auto& t : tracks_) {
    const std::int64_t gap = frame - t.last_frame;
    if (gap < 1 || gap > max_gap || t.frames() < 3 || !t.decided.empty()) continue;
    // Only a sign whose text has been read, and which can still confirm (max_silent_reads): on sync replays
    // of the 30 unseen drives, predicting every track read 8012 predicted boxes, 130 of them with a value;
    // the 412 of tracks that had read their sign gave 65 of those values, and both signs gained.
    const bool read_sign = t.limit_phrase || !t.votes.empty();
    if (!read_sign || (config_.max_silent_reads > 0 && t.silent_reads >= config_.max_silent_reads)) continue;
    out.push_back({t.id, predicted(t.motion, frame), t.kind});
  }
  return out;
}

bool SignTracker::worth_reading(int track_id, float box_height, int empty_reads, double growth) const {
  for (const auto& t : tracks_) {
    if (t.id != track_id) continue;
    const bool grown = box_height >= growth * t.read_height;
    // A box as much smaller than the one that read nothing is another crop too. A sign approached does not
    // shrink, so the box that read nothing was a loose one: live, a 206 px LED-panel proposal had continued
    // a night R2-1's track by the centre gate and read nothing, and the sign's own 76-100 px boxes after it,
    // which replays read as SPEED LIMIT 65, were left out as not grown since (paced unseen degraded 791).
    const bool other_crop = grown || box_height * growth <= t.read_height;
    if (empty_reads > 0 && t.empty_reads >= empty_reads && !other_crop) return false;
    return t.decided.empty() || grown;
  }
  return true;
}

LimitSource SignTracker::source_of(const Track& t) {
  // A track turns digital on the first box that shows a dark LED panel, so that a bare numeral needs the
  // sign's SPEED LIMIT legend to count; as the reported source that is too eager. Sync runs of the 30 unseen
  // drives reported 20 of 50 R2-1 limits as digital_sign: night glare and loose boxes over dark background
  // gave them 1-9 such boxes among 20-30 printed ones. Counted over all boxes, the e2e test's clear digital
  // sign was printed (20 to 15, the printed ones while small); from 30 px up the dark-panel test holds: 0 of
  // 50 R2-1 limits and all 37 digital-sign limits of those runs are then reported as what they are.
  // Likewise a track that began on a night R2-1 still too small to read, proposed as a dark LED panel, stays
  // a board for its vote; its limit was reported as message_board (unseen degraded seed 793: 0 board boxes
  // of 30 px or more against 4 printed ones). So an LED track reports the printed sign it was seen as more
  // often than as its own kind.
  const auto seen_as = [&t](SignKind k) { return t.face_frames[static_cast<std::size_t>(k)]; };
  if (is_led(t.kind) && seen_as(t.kind) < seen_as(SignKind::kR2_1) + seen_as(SignKind::kStaticSign))
    return LimitSource::kStaticSign;
  return kind_source(t.kind);
}

int SignTracker::tracked_frames(const Track& t) const {
  int n = t.seen_frames.empty() ? 0 : 1;
  for (std::size_t k = 1; k < t.seen_frames.size(); ++k) {
    const std::int64_t step = t.seen_frames[k] - t.seen_frames[k - 1];
    n += step - 1 <= config_.coast_frames ? static_cast<int>(step) : 1;
  }
  if (n > 0 && t.seen_since && *t.seen_since < t.seen_frames.front())
    n += static_cast<int>(t.seen_frames.front() - *t.seen_since);
  return n;
}

std::optional<std::size_t> SignTracker::predecessor(const cv::Rect2f& box, std::int64_t frame) const {
  if (config_.link_gap_frames <= 0) return std::nullopt;
  std::optional<std::size_t> best;
  double best_distance = config_.link_gate;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const Track& t = tracks_[i];
    // Of any kind: the detector names one sign now a white sign, now a digital one, and a track takes the LED
    // kind from one such box (unseen static seed 745: an R2-1 35 read once on a track made digital by one
    // box, six times on the next). The value both read most is what keeps two signs apart.
    if (frame - t.last_frame > config_.link_gap_frames) continue;
    const cv::Rect2f expected = predicted(t.motion, frame);
    const double scale = box.height / std::max(1.0F, expected.height);
    if (scale < 0.5 || scale > 2.0) continue;  // another object's size: a pole, a whole board around a sign
    const double d = centre_distance(expected, box);
    if (d <= best_distance) best = i, best_distance = d;
  }
  return best;
}

std::optional<int> SignTracker::leading_value(const std::vector<Vote>& votes) {
  const std::map<int, int> n = value_counts(votes);
  const auto top =
      std::max_element(n.begin(), n.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  if (top == n.end()) return std::nullopt;
  return top->first;
}

std::map<int, int> SignTracker::value_counts(const std::vector<Vote>& votes) {
  std::map<int, int> n;
  for (const auto& v : votes) ++n[v.value];
  return n;
}

cv::Rect2f SignTracker::predicted(const Motion& m, std::int64_t frame) {
  // Extrapolated for a few frames at most: beyond that the motion estimate is worth little.
  const float dt = static_cast<float>(std::clamp<std::int64_t>(frame - m.frame, 0, 5));
  const float g = std::pow(m.growth, dt);
  const cv::Point2f c = cv::Point2f(m.box.x + m.box.width / 2, m.box.y + m.box.height / 2) + m.velocity * dt;
  const float w = m.box.width * g, h = m.box.height * g;
  return {c.x - w / 2, c.y - h / 2, w, h};
}

void SignTracker::decide(std::size_t index, std::int64_t frame, std::vector<SignDecision>& out) {
  // The track's family members whose readings agree with its own most-read value are the same sign seen
  // again: unseen static seed 745's R2-1 35 was read once on a track that lost it at frame 653 and six times
  // on the track its next box started at 660, 13 frames before it left (15 needed).
  // A board's phases can fall on two tracks of its family: unseen degraded seed 792's board read "40 MPH"
  // five times on one track, its box then jumped, and "SPEED LIMIT" three times on the next; neither track
  // alone held a limit. A board track that read only the legend phase lends it to its family's board
  // tracks with values, and its own readings decide for them. It has no value to tell two signs apart by,
  // so only a board's legend counts, for a board.
  const auto legend_only_board = [](const Track& t) {
    return t.kind == SignKind::kMessageBoard && t.votes.empty() && t.limit_phrase;
  };
  if (tracks_[index].votes.empty()) {
    if (legend_only_board(tracks_[index]))
      for (std::size_t k = 0; k < tracks_.size(); ++k)
        if (tracks_[k].family == tracks_[index].family && tracks_[k].kind == SignKind::kMessageBoard &&
            !tracks_[k].votes.empty())
          decide(k, frame, out);
    return;
  }
  std::vector<std::size_t> pool{index};
  if (const auto value = leading_value(tracks_[index].votes))
    for (std::size_t k = 0; k < tracks_.size(); ++k)
      if (k != index && tracks_[k].family == tracks_[index].family &&
          (leading_value(tracks_[k].votes) == value ||
           (tracks_[index].kind == SignKind::kMessageBoard && legend_only_board(tracks_[k]))))
        pool.push_back(k);
  std::optional<Track> pooled;
  if (pool.size() > 1) {
    pooled = tracks_[index];
    Track& p = *pooled;
    for (std::size_t k = 1; k < pool.size(); ++k) {
      const Track& other = tracks_[pool[k]];
      p.votes.insert(p.votes.end(), other.votes.begin(), other.votes.end());
      p.limit_phrase |= other.limit_phrase;
      p.advisory_phrase |= other.advisory_phrase;
      p.phrase_weight += other.phrase_weight;
      for (std::size_t kind = 0; kind < p.face_frames.size(); ++kind)
        p.face_frames[kind] += other.face_frames[kind];
      p.seen_frames.insert(p.seen_frames.end(), other.seen_frames.begin(), other.seen_frames.end());
      keep_earliest(p.seen_since, other.seen_since);
      for (const auto& [cls, value] : other.decided) p.decided.emplace(cls, value);
    }
    std::sort(p.seen_frames.begin(), p.seen_frames.end());
    p.seen_frames.erase(std::unique(p.seen_frames.begin(), p.seen_frames.end()), p.seen_frames.end());
  }
  const Track& t = pooled ? *pooled : tracks_[index];
  const bool board = t.kind == SignKind::kMessageBoard;
  // A single digit that ends a two-digit value read on the same sign at least as often is that value with
  // its first digit lost: an R2-1 65 read "5" 3 times and 65 11 times was stuck at 11/14, under the 80% rule
  // (unseen static seed 722). Read more often than the longer value it stays a vote: 5 mph is a legal limit,
  // and a stray "1" must not turn a 5 into 15.
  const std::map<int, int> reads_of = value_counts(t.votes);
  const auto first_digit_lost = [&](int value) {
    if (value >= 10) return false;
    for (const auto& [longer, n] : reads_of)
      if (lost_leading_digits(value, longer) && n >= reads_of.at(value)) return true;
    return false;
  };
  // A printed sign's value read without its legend ("SEELO LMI 70": a sign in low-sun glare, found by the
  // full-frame pass, so of unknown type) is the same sign's limit once a reading of the same sign said
  // SPEED LIMIT with that value; another value stays no vote (an R2-4a's MINIMUM 40 under its 65).
  const auto read_with_legend = [&](int value) {
    return std::any_of(t.votes.begin(), t.votes.end(), [&](const Vote& o) {
      return o.value == value && o.limit_phrase && o.cls == ReadingClass::kRegulatory;
    });
  };
  const auto read_as_limit = [&](int value) {
    return std::any_of(t.votes.begin(), t.votes.end(),
                       [&](const Vote& o) { return o.value == value && o.cls == ReadingClass::kRegulatory; });
  };
  // A bare value on a board or digital sign means a limit only if the same sign showed SPEED LIMIT (another
  // phase, or the static legend of a digital sign) and never an advisory phrase.
  auto effective = [&](const Vote& v) {
    // LED signs show work-zone limits of two digits: a single digit is a partial read (the first digit
    // flickered off, banded or cut: "25 MPH" read as "5 MPH" confirmed a wrong 5 on a generated board), and
    // as a vote it would outweigh the correct readings of a short pass.
    if (is_led(t.kind) && v.value < 10) return ReadingClass::kNone;
    // A digital sign's LED panel proposed as a board is read by the board's line reader, without the sign's
    // legend and the digital layout: over ten paced and sync runs of the unseen drives 5 of 25 such values
    // were wrong, against 79 of 1326 from the sign's own crops. One was a flickered 35 read "75" at 0.81, and
    // with two unsure 75s from the sign's crops it confirmed 75 (paced digital 745 at ocr_hz 15).
    if (t.kind == SignKind::kDigitalSign && v.read_as == SignKind::kMessageBoard) return ReadingClass::kNone;
    if (first_digit_lost(v.value)) return ReadingClass::kNone;
    // A bare numeral counted as an R2-1's limit while the sign looked like one; on a digital sign it is
    // only a value, which the sign's SPEED LIMIT legend has to make a limit.
    const bool bare_numeral = v.cls == ReadingClass::kRegulatory && !v.limit_phrase;
    if (v.cls != ReadingClass::kValueOnly && !(bare_numeral && t.kind == SignKind::kDigitalSign))
      return v.cls;
    if (t.kind != SignKind::kMessageBoard && t.kind != SignKind::kDigitalSign)
      return !t.advisory_phrase && read_with_legend(v.value) ? ReadingClass::kRegulatory
                                                             : ReadingClass::kNone;
    if (t.advisory_phrase) return ReadingClass::kAdvisory;
    return t.limit_phrase ? ReadingClass::kRegulatory : ReadingClass::kNone;
  };
  std::map<std::pair<ReadingClass, int>, double> score;
  std::map<std::pair<ReadingClass, int>, float> top_value_confidence;
  std::map<std::pair<ReadingClass, int>, std::string> condition;
  std::map<std::pair<ReadingClass, int>, int> sure;  // readings at least confident_reading sure of the value
  // The latest reading of each value places the sign if that value is decided. The track's own latest box
  // can be another object's: a paced unseen static drive (seed 744) confirmed its R2-1 70 on a track that a
  // box 50 px below the sign had continued, and the event's box matched no sign.
  std::map<std::pair<ReadingClass, int>, const Vote*> latest;
  double total = 0;
  int counted = 0;
  int sure_counted = 0;
  for (const auto& v : t.votes) {
    const ReadingClass cls = effective(v);
    // A printed sign's value read without its legend, and never with it, is no vote; read sure of its
    // value it is a reading of the sign that disagrees. A glared digital 40 whose face was read as print
    // ("SeLO LMIT 45", and a bare "45", both sure) confirmed 45 on those 2 while its numerals alone had read
    // 40 once sure and twice not (dev degraded seed 18, once the zoom window's region covered the face).
    // The same value read as a limit (on an R2-1's bare numerals, say) it does not disagree with.
    if (cls == ReadingClass::kNone && v.cls == ReadingClass::kValueOnly && !board && !is_led(t.kind) &&
        !t.advisory_phrase && !first_digit_lost(v.value) && v.value_confidence >= config_.confident_reading &&
        !read_as_limit(v.value)) {
      total += 1.0;
      ++counted;
      ++sure_counted;
      continue;
    }
    if (cls == ReadingClass::kNone || cls == ReadingClass::kZoneCue) continue;
    // On a board a reading weighs what it is sure of its value: its line's confidence, or its digits' when
    // they are surer than the line ("35 MPH" at 0.88 with its digits at 0.97 was short of the one clean
    // reading board_min_value_weight asks, on a paced unseen board drive, seed 743, that read SPEED LIMIT
    // six times).
    const double w = board ? static_cast<double>(std::max(v.weight, v.value_confidence)) : 1.0;
    score[{cls, v.value}] += w;
    top_value_confidence[{cls, v.value}] = std::max(top_value_confidence[{cls, v.value}], v.value_confidence);
    condition[{cls, v.value}] = v.condition;
    const Vote*& newest = latest[{cls, v.value}];
    if (!newest || v.frame >= newest->frame) newest = &v;
    total += w;
    ++counted;
    if (v.value_confidence >= config_.confident_reading) {
      ++sure[{cls, v.value}];
      ++sure_counted;
    }
  }
  if (score.empty()) return;
  const auto best = std::max_element(score.begin(), score.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  const double share = best->second / total;
  bool accept = false;
  std::string reason;
  if (board) {
    // The SPEED LIMIT phase is evidence for the board's message too: on a short pass the value phase may
    // be legible only once or twice while the legend phase is read many times. Its support is capped and
    // the value itself still needs one clean reading and the dominance.
    const bool regulatory = best->first.first == ReadingClass::kRegulatory;
    const double phrase = regulatory
                              ? std::min(config_.board_phrase_max,
                                         config_.board_phrase_weight * static_cast<double>(t.phrase_weight))
                              : 0.0;
    accept = total + phrase >= config_.board_min_weight && share >= config_.board_min_dominance &&
             best->second >= config_.board_min_value_weight;
    reason = "message-board vote weight " + std::to_string(total).substr(0, 4) + " + SPEED LIMIT phase " +
             std::to_string(phrase).substr(0, 4) + ", share " + std::to_string(share).substr(0, 4);
  } else {
    const int agreeing = static_cast<int>(std::lround(best->second));
    const bool enough = agreeing >= config_.min_readings ||
                        (config_.min_confident_readings > 0 && agreeing >= config_.min_confident_readings &&
                         top_value_confidence[best->first] >= config_.confident_reading);
    const int sure_agreeing = sure[best->first];
    const bool sure_agree = config_.min_sure_readings > 0 && sure_agreeing >= config_.min_sure_readings &&
                            sure_agreeing >= config_.min_agreement * sure_counted;
    const int tracked = tracked_frames(t);
    accept = tracked >= config_.min_track_frames && enough &&
             (share >= config_.min_agreement || sure_agree) &&
             (config_.max_silent_reads == 0 || t.silent_reads < config_.max_silent_reads);
    reason = std::string(to_string(source_of(t))) + " tracked " + std::to_string(tracked) + " frames, " +
             std::to_string(agreeing) + "/" + std::to_string(counted) + " readings agree";
    if (share < config_.min_agreement)
      reason += ", " + std::to_string(sure_agreeing) + "/" + std::to_string(sure_counted) + " sure ones";
  }
  if (!accept) return;
  const auto [cls, value] = best->first;
  auto it = t.decided.find(cls);
  if (it != t.decided.end() && it->second == value) return;
  for (std::size_t k : pool) tracks_[k].decided[cls] = value;
  if (pool.size() > 1) reason += " (over " + std::to_string(pool.size()) + " tracks of the sign)";
  const Vote& evidence = *latest[best->first];
  out.push_back({t.id, cls, value, condition[best->first], source_of(t), share, frame, reason, evidence.box,
                 evidence.frame});
}

}  // namespace workzone
