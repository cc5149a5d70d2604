#include "workzone/speed/speed_stage.hpp"

#include <algorithm>
#include <cmath>

#include "workzone/core/types.hpp"
#include "workzone/speed/led_panels.hpp"
#include "workzone/speed/white_signs.hpp"

namespace workzone {
namespace {

nlohmann::json opt_json(const std::optional<int>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json box_json(const cv::Rect2f& b) {
  return {std::lround(b.x), std::lround(b.y), std::lround(b.width), std::lround(b.height)};
}

nlohmann::json value_confidence_json(const SpeedText& parsed) {
  if (!parsed.value_mph) return nullptr;
  return std::round(double{parsed.value_confidence} * 1000.0) / 1000.0;
}

// Each line with the confidence of each of its characters: the reading's mean hides which characters were
// unsure, and the value's digits are what matter.
nlohmann::json lines_json(const std::vector<TextLine>& lines) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& line : lines) {
    nlohmann::json chars = nlohmann::json::array();
    for (const float c : line.text.char_confidences) chars.push_back(std::round(double{c} * 100.0) / 100.0);
    out.push_back({{"text", line.text.text}, {"char_confidences", std::move(chars)}});
  }
  return out;
}

FrameVote pick_reading(const SpeedText& kept, float kept_confidence, const SpeedText& other,
                       float other_confidence) {
  const bool kept_value = kept.value_mph.has_value(), other_value = other.value_mph.has_value();
  if (kept_value && other_value && *kept.value_mph != *other.value_mph) {
    // A value that ends the other one is that value with its first digit lost (flickered off, banded, cut).
    if (lost_leading_digits(*other.value_mph, *kept.value_mph)) return {kept, kept_confidence};
    if (lost_leading_digits(*kept.value_mph, *other.value_mph)) return {other, other_confidence};
    FrameVote cancelled{kept, kept_confidence};
    cancelled.text.value_mph.reset();
    cancelled.text.cls = ReadingClass::kNone;
    cancelled.text.reason = "two readings of one frame disagree: " + std::to_string(*kept.value_mph) +
                            " and " + std::to_string(*other.value_mph);
    return cancelled;
  }
  if (kept_value != other_value)
    return other_value ? FrameVote{other, other_confidence} : FrameVote{kept, kept_confidence};
  return other_confidence > kept_confidence ? FrameVote{other, other_confidence}
                                            : FrameVote{kept, kept_confidence};
}

}  // namespace

SpeedColumns speed_columns(const SpeedLimitState& s) {
  SpeedColumns c;
  c.speed_limit_mph = s.speed_limit_mph;
  if (s.speed_limit_mph) {
    c.speed_source = to_string(s.source);
    c.speed_confidence = std::round(s.confidence * 1000.0) / 1000.0;
    c.speed_confirmed_frame = s.frame_confirmed;
  }
  c.pending_limit_mph = s.pending_limit_mph;
  c.advisory_mph = s.advisory_mph;
  if (s.conditional_limit_mph)
    c.conditional = std::to_string(*s.conditional_limit_mph) + " " + s.conditional;  // "45 workers_present"
  return c;
}

FrameVote frame_vote(const SpeedText& kept, float kept_confidence, const SpeedText& other,
                     float other_confidence) {
  FrameVote vote = pick_reading(kept, kept_confidence, other, other_confidence);
  // The reading left out still saw what it saw: a crop that read only "SPEED LMIT" next to one that read
  // "50" is the legend the value needs on a digital sign (a blurred 50 had 4 of 5 readings, its legend read
  // only in such a frame, and stayed unconfirmed), and an advisory phrase must never be lost.
  vote.text.limit_phrase = kept.limit_phrase || other.limit_phrase;
  vote.text.advisory_phrase = kept.advisory_phrase || other.advisory_phrase;
  return vote;
}

SpeedStage::SpeedStage(std::unique_ptr<SpeedReader> reader, const SpeedConfig& config)
    : reader_(std::move(reader)), config_(config), tracker_(config.confirm) {}

SpeedStepOutput SpeedStage::step(const FramePerception& p, const cv::Mat& image, ZoneState zone) {
  std::vector<SpeedCandidate> candidates = speed_candidates(p.detections, image);
  // A coasted box does not cover a proposal: the sign has moved on from it, and its own proposal is its
  // position. It does cover a predicted box: it is read already, and lags only by a frame or two.
  const auto covered_by = [&](const cv::Rect2f& box, bool coasted_covers = false) {
    const cv::Point2f c(box.x + box.width / 2, box.y + box.height / 2);
    for (const auto& d : candidates)
      if ((coasted_covers || !d.coasted) && (box_iou(d.box, box) > 0.2 || d.box.contains(c))) return true;
    return false;
  };
  // LED boards no detector proposed (dark panels with lit dots) are read as message boards.
  const HalfResHsv hsv = config_.led_panels || config_.white_signs ? half_res_hsv(image) : HalfResHsv{};
  if (config_.led_panels) {
    int added = 0;
    for (const LedPanel& panel : led_panel_proposals(hsv))
      if (added < 2 && !covered_by(panel.box))
        candidates.push_back({panel.box, panel.digital ? SignKind::kDigitalSign : SignKind::kMessageBoard}),
            ++added;
  }
  // Sign faces a text region may come to hold (see drop_holding below).
  std::vector<cv::Rect2f> sign_faces;
  for (const auto& c : candidates)
    if (!is_led(c.kind)) sign_faces.push_back(c.box);
  // White regulatory signs too small for the detector, as signs of unknown type: only their SPEED LIMIT
  // legend can make a limit.
  if (config_.white_signs) {
    int added = 0;
    for (const cv::Rect2f& box : white_sign_proposals(hsv))
      if (added < 2 && !covered_by(box)) {
        candidates.push_back({box, SignKind::kStaticSign}), ++added;
        sign_faces.push_back(box);
      }
  }
  // Text regions found by the full-frame pass join the candidates wherever nothing else covers them. An
  // LED panel proposal inside a region is no reason to drop it: it is often the lower part of the digital
  // sign's face that the region holds.
  regions_.update(image, p.frame);
  regions_.drop_holding(sign_faces);
  for (const TextRegion* r : regions_.live(p.frame)) {
    if (!covered_by(r->box)) candidates.push_back({r->box, r->kind});
  }
  if (config_.predict_missed_frames > 0) {
    const cv::Rect2f bounds(0.0F, 0.0F, static_cast<float>(image.cols), static_cast<float>(image.rows));
    std::vector<SignTracker::Prediction> missed =
        tracker_.predictions(p.frame, config_.predict_missed_frames);
    std::stable_sort(missed.begin(), missed.end(),
                     [](const auto& a, const auto& b) { return a.box.area() > b.box.area(); });
    int added = 0;
    for (const auto& m : missed) {
      if (m.kind == SignKind::kUnknown) continue;
      const cv::Rect2f inside = m.box & bounds;
      // A sign leaving the frame is no longer legible, and its crop would be of the frame's edge.
      if (added >= 2 || inside.area() < 0.8F * m.box.area() || inside.height < config_.min_candidate_px ||
          covered_by(inside, /*coasted_covers=*/true))
        continue;
      SpeedCandidate c{inside, m.kind};
      c.predicted_for_track = m.track_id;
      candidates.push_back(c);
      ++added;
    }
  }
  frame_ = p.frame;
  time_sec_ = p.time_sec;
  candidates_ = candidates;
  const auto submit = [&] {
    const bool full_pass = reader_->submit(p.frame, p.time_sec, image, candidates);
    if (full_pass && reader_->mode() != SpeedReaderMode::kSync) full_pass_frames_[p.frame] = image.clone();
    std::erase_if(full_pass_frames_, [&](const auto& kv) { return p.frame - kv.first > 90; });
  };
  if (reader_->mode() == SpeedReaderMode::kSync || config_.live_skip_after_empty_reads == 0) {
    submit();
    return consume(candidates, reader_->poll(p.time_sec), zone, image);
  }
  // Live: the readings that arrived first, so the candidates' tracks, and what they read, are known when the
  // next pass is chosen (a live reading is of an earlier frame anyway).
  SpeedStepOutput out = consume(candidates, reader_->poll(p.time_sec), zone, image);
  skip_unchanged(candidates, candidate_tracks_[p.frame]);
  submit();
  return out;
}

void SpeedStage::skip_unchanged(std::vector<SpeedCandidate>& candidates,
                                const std::vector<TrackedCandidate>& tracked) const {
  for (std::size_t i = 0; i < candidates.size() && i < tracked.size(); ++i)
    candidates[i].skip_reading =
        tracked[i].track >= 0 &&
        !tracker_.worth_reading(tracked[i].track, candidates[i].box.height,
                                config_.live_skip_after_empty_reads, config_.live_reread_growth);
}

SpeedStepOutput SpeedStage::finish(ZoneState zone) {
  if (frame_ < 0) return {};
  reader_->drain();
  std::vector<SpeedReading> readings = reader_->poll();
  if (readings.empty()) return {};
  return consume(candidates_, std::move(readings), zone, cv::Mat());
}

SpeedStepOutput SpeedStage::consume(const std::vector<SpeedCandidate>& candidates,
                                    std::vector<SpeedReading> readings, ZoneState zone,
                                    const cv::Mat& image) {
  SpeedStepOutput out;
  const FramePerception p{frame_, time_sec_, {}, std::nullopt};
  const bool new_frame = !image.empty();
  readings_ += static_cast<std::int64_t>(readings.size());

  // Every candidate is observed every frame (the track's frame count is the 15-frame rule); a reading is
  // attached to the candidate it was taken from: the same index when it is from this frame (sync mode),
  // otherwise the best-overlapping candidate of the same kind now (async: the sign moved meanwhile).
  std::vector<SignObservation> obs;
  obs.reserve(candidates.size());
  // Candidates start being tracked at 3/4 of the reading size: a track's kind is fixed when it starts, and
  // below that the digital-sign test (dark LED panel) has too few pixels to be reliable.
  std::vector<int> obs_of(candidates.size(), -1);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (candidates[i].box.height < 0.75 * config_.min_candidate_px) continue;
    obs_of[i] = static_cast<int>(obs.size());
    obs.push_back({candidates[i].box, candidates[i].kind, std::nullopt, 0.0F, candidates[i].coasted});
    if (candidates[i].predicted_for_track >= 0) {
      obs.back().read_for_track = candidates[i].predicted_for_track;
      obs.back().predicted_in = p.frame;
    }
  }
  const auto board_lines = [](const SpeedReading& r) {
    return !r.full_frame && r.kind == SignKind::kMessageBoard && !r.reading.text.empty();
  };
  const auto attach = [&](std::size_t i, const SpeedReading& r) {
    obs[i].board_lines |= board_lines(r);
    if (!obs[i].reading) {
      obs[i].reading = r.reading.parsed;
      obs[i].confidence = r.reading.confidence;
      return;
    }
    FrameVote vote = frame_vote(*obs[i].reading, obs[i].confidence, r.reading.parsed, r.reading.confidence);
    obs[i].reading = std::move(vote.text);
    obs[i].confidence = vote.confidence;
  };
  // The observation each reading went to, so the written reading names its track.
  std::vector<int> reading_obs;
  reading_obs.reserve(readings.size());
  for (const auto& r : readings) {
    reading_obs.push_back(-1);
    const auto& parsed = r.reading.parsed;
    out.readings.push_back({{"frame", r.frame},
                            {"used_frame", p.frame},
                            {"kind", to_string(r.kind)},
                            {"full_frame", r.full_frame},
                            {"text", r.reading.text},
                            {"class", to_string(parsed.cls)},
                            {"value_mph", opt_json(parsed.value_mph)},
                            {"confidence", std::round(double{r.reading.confidence} * 1000.0) / 1000.0},
                            {"value_confidence", value_confidence_json(parsed)},
                            {"lines", lines_json(r.reading.lines)},
                            {"colour", to_string(r.reading.colour)},
                            {"box", box_json(r.box)}});
    if (!r.full_frame && r.frame == p.frame && r.candidate >= 0 &&
        static_cast<std::size_t>(r.candidate) < candidates.size() &&
        candidates[static_cast<std::size_t>(r.candidate)].predicted_for_track >= 0)
      out.readings.back()["predicted"] = true;
    if (!r.full_frame && r.frame == p.frame && r.candidate >= 0 &&
        static_cast<std::size_t>(r.candidate) < obs_of.size() &&
        obs_of[static_cast<std::size_t>(r.candidate)] >= 0) {
      reading_obs.back() = obs_of[static_cast<std::size_t>(r.candidate)];
      attach(static_cast<std::size_t>(reading_obs.back()), r);
      continue;
    }
    // A reading of an earlier frame (live: OCR runs at its own rate) goes to the track its candidate was on
    // then. By box overlap with this frame's candidates it was lost whenever the sign had moved on: a paced
    // replay of a generated drive (static seed 11, readings 10-30 frames late) confirmed none of 4 signs.
    // A late full-frame reading likewise goes to the track of the candidate it overlapped in its own frame:
    // matched against this frame's boxes instead, a paced unseen static drive's "SPEED LIMIT 70" of 15
    // frames before went to a text region left behind by the sign, which confirmed the 70 on that box.
    if (r.frame < p.frame) {
      int track = -1;
      bool predicted = false;  // read where its track predicted the sign in that frame
      if (const auto then = candidate_tracks_.find(r.frame); then != candidate_tracks_.end()) {
        const auto& tracked = then->second;
        if (!r.full_frame && r.candidate >= 0 && static_cast<std::size_t>(r.candidate) < tracked.size()) {
          track = tracked[static_cast<std::size_t>(r.candidate)].track;
          predicted = tracked[static_cast<std::size_t>(r.candidate)].predicted;
          if (predicted) out.readings.back()["predicted"] = true;
        }
        double best_iou = 0.05;
        for (std::size_t c = 0; r.full_frame && c < tracked.size(); ++c) {
          const double v = box_iou(r.box, tracked[c].box);
          if (tracked[c].track >= 0 && v > best_iou) track = tracked[c].track, best_iou = v;
        }
      }
      if (track >= 0) {
        reading_obs.back() = static_cast<int>(obs.size());
        SignObservation late{r.box, r.kind, r.reading.parsed, r.reading.confidence};
        late.read_for_track = track;
        late.read_in = r.frame;
        late.board_lines = board_lines(r);
        if (predicted) late.predicted_in = r.frame;
        obs.push_back(std::move(late));
        continue;
      }
    }
    // A late full-frame reading's box is where its text was when its frame was read: what overlaps that
    // box now is something else (the sign has moved on), so it starts a region from that frame instead.
    const bool late_full = r.full_frame && r.frame < p.frame;
    // The observation of this frame that `box` overlaps most (-1: none above `min_iou`).
    const auto overlapped = [&](const cv::Rect2f& box, double min_iou) {
      int best = -1;
      for (std::size_t i = 0; i < obs.size(); ++i) {
        if (!r.full_frame && obs[i].kind != r.kind) continue;
        // Text the full-frame pass found where only a predicted box is starts a region below: a proposal
        // for the frames to come, which the predicted box is not. Taken by the predicted box instead, unseen
        // degraded 793's night R2-1 60 lost the region that kept it in view, and was not confirmed.
        if (r.full_frame && obs[i].predicted_in) continue;
        const double v = box_iou(box, obs[i].box);
        if (v > min_iou) best = static_cast<int>(i), min_iou = v;
      }
      return best;
    };
    const int best = late_full ? -1 : overlapped(r.box, r.full_frame ? 0.05 : 0.2);
    if (best >= 0) {
      reading_obs.back() = best;
      attach(static_cast<std::size_t>(best), r);
    } else if (r.full_frame && !parsed.overlay &&
               (parsed.cls != ReadingClass::kNone || parsed.limit_phrase || parsed.cue != ZoneCue::kNone)) {
      // Text no detector proposed: from now on a tracked region, read at the candidate rate and observed
      // every frame like a detection. An LED board is dark; anything else is read as a sign of unknown type
      // (so a bare numeral never counts as an R2-1).
      SignKind kind = r.reading.colour == SignColour::kDark ? SignKind::kMessageBoard : SignKind::kStaticSign;
      const cv::Mat* read_image = new_frame ? &image : nullptr;  // the frame the text was read in
      if (late_full) {
        const auto it = full_pass_frames_.find(r.frame);
        read_image = new_frame && it != full_pass_frames_.end() ? &it->second : nullptr;
      }
      cv::Rect2f text_box = r.box;
      bool face_box = false;
      const bool white = r.reading.colour == SignColour::kWhite || r.reading.colour == SignColour::kUnknown;
      std::optional<cv::Rect2f> face;  // the white sign face the text is part of
      bool legend_read = false;
      if (kind == SignKind::kStaticSign && white && read_image) {
        const float w = text_box.width, h = text_box.height;
        if (parsed.limit_phrase && !parsed.value_mph) {
          // A white SPEED LIMIT legend without its value: the numerals (printed, or an LED panel) are below
          // it, so the region covers the whole face, and the face's lower part tells an R2-1 from a digital
          // sign like a detection's.
          face = cv::Rect2f(text_box.x - 0.15F * w, text_box.y - 0.25F * h, 1.3F * w, 2.7F * h);
          legend_read = true;
        } else if (parsed.value_mph && !parsed.limit_phrase && r.reading.lines.size() == 1 && w >= 0.9F * h) {
          // A white sign's value alone (the zoom window finds an R2-1's numerals from ~25 px, its legend
          // later): its region covers the face the numerals are the lower part of, so the region's
          // readings can see the legend. The numerals are ~0.42 of the face's height, 1.15 of theirs below
          // its top, and centred (unseen glare drive 816's R2-1 65 at 27 and 59 px); a bare value counted
          // only with a SPEED LIMIT read on the same sign, and still does: the face is of unknown type, or
          // digital. A line taller than wide is not the numerals: the whole frame's pass boxed a whole 32 px
          // sign as one line "60" (unseen static 743), and a region 2.6 times its size split its track.
          const float cx = text_box.x + 0.5F * w;
          face = cv::Rect2f(cx - 1.0F * h, text_box.y - 1.25F * h, 2.0F * h, 2.6F * h);
        }
      }
      if (face) {
        const auto as_sign = speed_candidates({Detection{"Regulatory Sign", 1.0F, *face}}, *read_image);
        if (!as_sign.empty()) {
          if (legend_read || as_sign.front().kind == SignKind::kDigitalSign) kind = as_sign.front().kind;
          text_box = as_sign.front().box;
          face_box = true;
        }
      }
      const auto region =
          read_image ? regions_.add(*read_image, r.frame, text_box, kind, !face_box) : std::nullopt;
      // Followed to this frame, late text may be on a sign a detection has found since: it is read there.
      const int now_on = region && late_full ? overlapped(region->box, 0.05) : -1;
      if (now_on >= 0) {
        reading_obs.back() = now_on;
        attach(static_cast<std::size_t>(now_on), r);
      } else if (region) {
        reading_obs.back() = static_cast<int>(obs.size());
        obs.push_back({region->box, kind, parsed, r.reading.confidence});
        if (region->seen_since < r.frame) obs.back().seen_since = region->seen_since;
      } else if (!late_full) {
        reading_obs.back() = static_cast<int>(obs.size());
        obs.push_back({r.box, SignKind::kUnknown, parsed, r.reading.confidence});
      }
    }
  }

  std::vector<int> ids;
  const std::vector<SignDecision> decisions = tracker_.update(p.frame, obs, &ids, new_frame);
  if (new_frame) {
    std::vector<TrackedCandidate>& tracked = candidate_tracks_[p.frame];
    tracked.clear();
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      tracked.push_back({candidates[i].box, -1, candidates[i].predicted_for_track >= 0});
      if (obs_of[i] >= 0 && static_cast<std::size_t>(obs_of[i]) < ids.size())
        tracked.back().track = ids[static_cast<std::size_t>(obs_of[i])];
    }
    // A reading older than a few seconds is of no use to a track (they end after max_missed_frames).
    candidate_tracks_.erase(candidate_tracks_.begin(), candidate_tracks_.lower_bound(p.frame - 150));
  }
  for (std::size_t k = 0; k < reading_obs.size(); ++k)
    out.readings[k]["track_id"] = reading_obs[k] >= 0 &&
                                          static_cast<std::size_t>(reading_obs[k]) < ids.size() &&
                                          ids[static_cast<std::size_t>(reading_obs[k])] >= 0
                                      ? nlohmann::json(ids[static_cast<std::size_t>(reading_obs[k])])
                                      : nlohmann::json(nullptr);

  for (std::size_t i = 0; i < obs.size() && i < ids.size(); ++i) {
    if (ids[i] < 0 || !obs[i].reading || obs[i].reading->cue == ZoneCue::kNone) continue;
    const int cue = static_cast<int>(obs[i].reading->cue);
    if (!cues_emitted_.insert({ids[i], cue}).second) continue;
    // Zone cues from text are reported only; the temporal state machine is driven by the detector's cues.
    out.events.push_back({{"type", "zone_cue"},
                          {"frame", p.frame},
                          {"time_sec", p.time_sec},
                          {"cue", to_string(obs[i].reading->cue)},
                          {"text", obs[i].reading->normalized},
                          {"track_id", ids[i]},
                          {"box", box_json(obs[i].box)}});
  }

  // Where the sign is: where it was last read with the decided value, and in which frame (a live source's
  // reading arrives up to a second after its crop, when the sign may have left the frame).
  const auto add_box = [&](nlohmann::json& j, const SignDecision& d) {
    j["box"] = box_json(d.box);
    j["box_frame"] = d.box_frame;
  };
  const auto write_events = [&](const std::vector<SpeedEvent>& events, const SignDecision* d) {
    for (const auto& e : events) {
      const auto& s = limits_.state();
      nlohmann::json j = {{"type", "speed_limit"},
                          {"frame", p.frame},
                          {"time_sec", p.time_sec},
                          {"field", e.field},
                          {"from", opt_json(e.from)},
                          {"to", opt_json(e.to)},
                          {"speed_limit_mph", opt_json(s.speed_limit_mph)},
                          {"pending_limit_mph", opt_json(s.pending_limit_mph)},
                          {"advisory_mph", opt_json(s.advisory_mph)},
                          {"reason", e.reason}};
      if (d) {
        j["track_id"] = d->track_id;
        j["source"] = to_string(d->source);
        j["confidence"] = std::round(d->confidence * 1000.0) / 1000.0;
        add_box(j, *d);
      }
      if (e.field == "speed_limit_mph" && e.to) ++limits_confirmed_;
      out.events.push_back(std::move(j));
    }
  };
  // One decision at a time, so each event names the sign (track and box) that caused it. Every sign's
  // decision is also an event of its own: a second sign confirming the limit already in force changes no
  // field, but it is still a sign that was read (the evaluation scores signs).
  for (const auto& d : decisions) {
    nlohmann::json j = {{"type", "speed_sign"},
                        {"frame", p.frame},
                        {"time_sec", p.time_sec},
                        {"track_id", d.track_id},
                        {"class", to_string(d.cls)},
                        {"value_mph", d.value_mph},
                        {"source", to_string(d.source)},
                        {"confidence", std::round(d.confidence * 1000.0) / 1000.0},
                        {"reason", d.reason}};
    if (!d.condition.empty()) j["condition"] = d.condition;
    add_box(j, d);
    out.events.push_back(std::move(j));
    write_events(limits_.update(p.frame, {d}, zone), &d);
  }
  write_events(limits_.update(p.frame, {}, zone), nullptr);
  out.columns = speed_columns(limits_.state());
  return out;
}

}  // namespace workzone
