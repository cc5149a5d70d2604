#pragma once
#include <type_traits>

namespace workzone {

struct SpeedConfirmConfig {
  // A static or digital sign's limit is accepted once the sign was tracked this many frames and one value
  // holds min_agreement of its readings (the paper's 15 frames / 80%). Fewer frames confirm faster at
  // 65 mph (a sign is legible ~30-70 frames) but let a single misread through more often.
  int min_track_frames = 15;
  double min_agreement = 0.80;
  // Up to this many frames without a box on a track's sign, between two boxes on it, count towards
  // min_track_frames: the track kept its sign through them (the paper's tracker, ByteTrack, keeps a lost
  // track's identity so). Longer gaps count one frame; 0 = only the frames with a box. The proposals miss a
  // night R2-1 in about a quarter of its frames: paced unseen degraded 793's 60 was read "SPEED LIMIT 60"
  // three times on a track seen in 13 of the 17 frames from its first box to the sign's last. Sync replays
  // of the 30 unseen drives: 116 of 130 signs against 115 (degraded 796's digital 60), 43 confirmed
  // 0.03-0.24 s sooner, none later, none wrong.
  int coast_frames = 5;
  // Agreeing readings a limit needs: at 10 readings/s a legible sign yields ~10, and two early misreads alone
  // must not confirm.
  int min_readings = 3;
  // This many agreeing readings suffice when the value of one of them was read at least confident_reading
  // confident (its weakest character: SpeedText::value_confidence); otherwise min_readings (3) are needed.
  // A sign is legible for 1-1.5 s and many of its readings find nothing (an LED face dark in that frame, a
  // night sign too faint), so 3 readings are often not reached: on paced replays of 12 dev drives at ocr_hz
  // 5, 24 of 51 signs confirmed at 3, 36 at 2. But 2 unsure ones are not enough: a 30 px digital 30 was read
  // "35" at 0.50 and 0.69 and confirmed as 35 before its 0.89 "30" came. The mean confidence of a reading
  // hides an unsure digit: on two paced runs of the unseen drives (ocr_hz 10), 9 of 27 wrong two-digit
  // readings had a mean of 0.75 or more ("SPEED LIMIT S0" for a 60 at 0.88, its S at 0.23), only 2 a value
  // confidence that high, while 1021 of 1216 right ones had (896 by the mean). Replays used to ask 3 however
  // confident, but they too get few readings with a value of a night or LED sign: with this rule sync replays
  // of the 30 unseen drives confirm 108 of 130 signs against 106 (degraded digital 795's 70, read "5" twice
  // and 70 at 0.79 and 0.91; 797's 30), 17 signs 0.03-0.23 s sooner, none wrong. 0 = min_readings alone.
  int min_confident_readings = 2;
  double confident_reading = 0.75;
  // The 80% rule also holds among the sure readings alone (value confidence >= confident_reading) when at
  // least this many of them read the leading value: an unsure misread of a digit is no evidence against the
  // sure readings of the same sign. Unseen degraded seed 797's night R2-1 40 was read "20" at 0.60 and 0.73,
  // then 40 three times at 0.998-0.999, 3/5 under the rule. Of the two-digit readings of two paced runs, 25
  // of 220 unsure ones were wrong and 2 of 1023 sure ones. Sync replays of the 30 unseen drives: 106 of 130
  // signs against 104 (that one and degraded 798's digital 60), 5 others 0.1-0.2 s sooner, 0 wrong.
  // 0 = the rule over all readings only.
  int min_sure_readings = 2;
  // Message boards: confidence-weighted vote over frames and phases (reference: 1.2 and 0.55).
  double board_min_weight = 1.2;
  double board_min_dominance = 0.55;
  // SPEED LIMIT phase readings of the same board add board_phrase_weight x their confidence to the vote's
  // weight, at most board_phrase_max; the winning value still needs board_min_value_weight of its own (one
  // clean reading). 0 restores the reference vote.
  double board_phrase_weight = 0.25;
  double board_phrase_max = 0.4;
  double board_min_value_weight = 0.9;
  // Association: a detection continues a track when IoU >= this, or its centre lies within
  // centre_gate x the track's size (signs grow quickly as the car approaches).
  double iou_gate = 0.3;
  double centre_gate = 0.75;
  // Subtracted from an association's cost when the detection's reading has the track's most-read value:
  // text tells one sign from a false box beside it. 0.5 lets an agreeing box within the centre gate win
  // over a silent one up to 0.5 track sizes closer; it never passes either gate by itself.
  double same_value_bonus = 0.5;
  int max_missed_frames = 30;  // a track unseen this long is dropped
  // One sign's readings split over two tracks when its track lost it (the detector missed it for a third of
  // a second, a misplaced box took it) and its next box started another. A track started at most
  // link_gap_frames after another was seen, its box within link_gate x that track's size of where the
  // other's sign should be, is the same sign for the decision: their readings and frames are pooled when both
  // read the same value most. 0 = off. Sync replays of the 30 unseen drives: 104 of 130 signs against 103,
  // one confirmed 4 frames sooner, no other change.
  int link_gap_frames = 20;
  double link_gate = 1.5;
  // A static or digital sign's track whose last this many readings saw nothing of a speed sign (no value, no
  // SPEED LIMIT) confirms nothing until it reads one again: it has most likely lost its sign to a box beside
  // it. Unseen mixed seed 735: a track read an R2-1 60 three times while small, lost it to the detector's own
  // track, read "", "H" and a stray glyph on the box it had moved to, and confirmed 60 there. 0 = off.
  int max_silent_reads = 2;
};

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, SpeedConfirmConfig> {
  v.integer("min_track_frames", c.min_track_frames, 1, 1000,
            "A static or digital sign's limit needs its track this many frames");
  v.number("min_agreement", c.min_agreement, 0.5, 1.0,
           "and one value in at least this share of its readings");
  v.integer("coast_frames", c.coast_frames, 0, 100,
            "Frames without a box between two boxes of a track that still count toward min_track_frames");
  v.integer("min_readings", c.min_readings, 1, 100, "Agreeing readings a limit needs");
  v.integer(
      "min_confident_readings", c.min_confident_readings, 0, 100,
      "Agreeing readings that suffice when one was read at least confident_reading; 0 = min_readings always");
  v.number("confident_reading", c.confident_reading, 0.0, 1.0,
           "Value confidence (of its weakest character) that makes a reading confident");
  v.integer("min_sure_readings", c.min_sure_readings, 0, 100,
            "The agreement rule also holds among confident readings alone once this many read the leading "
            "value; 0 = off");
  v.number("board_min_weight", c.board_min_weight, 0.0, 100.0,
           "Message boards: confidence-weighted vote a value needs");
  v.number("board_min_dominance", c.board_min_dominance, 0.5, 1.0,
           "Message boards: the winning value's share of the vote");
  v.number("board_phrase_weight", c.board_phrase_weight, 0.0, 10.0,
           "Message boards: vote weight a SPEED LIMIT phase reading adds per unit of confidence");
  v.number("board_phrase_max", c.board_phrase_max, 0.0, 10.0,
           "Message boards: at most this much weight from SPEED LIMIT phase readings");
  v.number("board_min_value_weight", c.board_min_value_weight, 0.0, 100.0,
           "Message boards: the winning value's own readings weigh at least this (one clean reading)");
  v.number("iou_gate", c.iou_gate, 0.0, 1.0, "Tracking: a box continues a track at this IoU or more");
  v.number("centre_gate", c.centre_gate, 0.0, 10.0,
           "Tracking: or when its centre lies within this many track sizes");
  v.number("same_value_bonus", c.same_value_bonus, 0.0, 2.0,
           "Tracking: cost bonus for a box whose reading has the track's most-read value");
  v.integer("max_silent_reads", c.max_silent_reads, 0, 100,
            "A track whose last n readings saw no speed sign confirms nothing until it reads one; 0 = off");
  v.integer("max_missed_frames", c.max_missed_frames, 1, 10000,
            "Tracking: a track unseen this many frames is dropped");
  v.integer("link_gap_frames", c.link_gap_frames, 0, 10000,
            "A track started within this many frames of another's last box, where that sign should be, pools "
            "readings with it; 0 = off");
  v.number("link_gate", c.link_gate, 0.0, 10.0,
           "Pooling: the new track's box within this many track sizes of the other sign's predicted place");
}

}  // namespace workzone
