#include <array>
#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "workzone/speed/speed_limit_state.hpp"

namespace workzone {
namespace {

SpeedText text(const char* s, SignColour colour, SignKind kind) {
  return parse_speed_text(s, {colour, kind, false});
}

SignObservation obs(float x, SignKind kind, std::optional<SpeedText> reading = std::nullopt,
                    float conf = 0.9F) {
  return {cv::Rect2f(x, 100, 40, 50), kind, std::move(reading), conf};
}

// Parsed text has no character confidences, so no reading here is sure enough for the confident pair; the
// rules with two agreeing readings enough, for tests whose few readings are about another rule.
SpeedConfirmConfig two_readings() {
  SpeedConfirmConfig c;
  c.min_readings = 2;
  return c;
}

/// A digital sign seen frames 0..frames-1 at x 300 + speed * f, its legend read every `every`-th frame;
/// no decision may come of it (it stays under the 15-frame rule).
void see_digital_sign(SignTracker& tracker, int frames, int every, const char* legend, float speed = 0.0F) {
  for (int f = 0; f < frames; ++f) {
    std::optional<SpeedText> r;
    if (f % every == 0) r = text(legend, SignColour::kWhite, SignKind::kDigitalSign);
    EXPECT_TRUE(
        tracker.update(f, {obs(300.0F + speed * static_cast<float>(f), SignKind::kDigitalSign, r)}).empty());
  }
}

/// A static sign seen frames 0-19 at x 300 and read reads[f / 4] on every 4th frame: the decisions made.
std::vector<SignDecision> see_static_sign_read(SignTracker& tracker, const std::array<const char*, 5>& reads,
                                               const std::array<float, 5>& value_confidences = {}) {
  std::vector<SignDecision> out;
  for (int f = 0; f < 20; ++f) {
    std::optional<SpeedText> r;
    if (f % 4 == 0) {
      r = text(reads[static_cast<std::size_t>(f / 4)], SignColour::kWhite, SignKind::kStaticSign);
      r->value_confidence = value_confidences[static_cast<std::size_t>(f / 4)];
    }
    for (auto& d : tracker.update(f, {obs(300, SignKind::kStaticSign, r)})) out.push_back(d);
  }
  return out;
}

// Frames 0-9 of an R2-1 standing still at `box`, unread; returns its track id.
int track_still_r2_1(SignTracker& tracker, const cv::Rect2f& box) {
  std::vector<int> ids;
  for (int f = 0; f < 10; ++f) tracker.update(f, {{box, SignKind::kR2_1, {}, 0.0F}}, &ids);
  return ids.at(0);
}

TEST(SignTracker, ConfirmsStaticSignAfterFifteenFramesWithAgreement) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<SignDecision> all;
  for (int f = 0; f < 20; ++f) {
    std::optional<SpeedText> r;
    if (f % 3 == 0) r = text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kStaticSign);
    auto d = tracker.update(f, {obs(300.0F + 2.0F * static_cast<float>(f), SignKind::kStaticSign, r)});
    for (auto& x : d) all.push_back(x);
    if (f < 14) {
      EXPECT_TRUE(d.empty()) << "confirmed too early at frame " << f;
    }
  }
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].value_mph, 45);
  EXPECT_EQ(all[0].cls, ReadingClass::kRegulatory);
  EXPECT_EQ(all[0].frame, 14);
  EXPECT_EQ(tracker.track_count(), 1U);
}

// A sign found late by the full-frame pass, whose text region was followed back 8 frames, has been tracked
// since then: its third agreeing reading (frame 108) confirms it, where it would wait for the 15th frame of
// its own track (114).
TEST(SignTracker, ASignFollowedBackHasBeenTrackedSinceThen) {
  const auto confirm = [](std::optional<std::int64_t> seen_since) {
    SignTracker tracker(SpeedConfirmConfig{});
    std::vector<SignDecision> all;
    for (int f = 100; f < 120; ++f) {
      std::optional<SpeedText> r;
      if (f % 3 == 0) r = text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kStaticSign);
      SignObservation o = obs(300.0F + 2.0F * static_cast<float>(f - 100), SignKind::kStaticSign, r);
      if (f == 100) o.seen_since = seen_since;
      for (auto& d : tracker.update(f, {o})) all.push_back(d);
    }
    return all;
  };
  const std::vector<SignDecision> followed = confirm(92);
  ASSERT_EQ(followed.size(), 1U);
  EXPECT_EQ(followed[0].value_mph, 45);
  EXPECT_EQ(followed[0].frame, 108);
  EXPECT_EQ(followed[0].reason, "static_sign tracked 17 frames, 3/3 readings agree");
  const std::vector<SignDecision> own = confirm(std::nullopt);
  ASSERT_EQ(own.size(), 1U);
  EXPECT_EQ(own[0].frame, 114);
}

// Two boxes near a sign's track, neither overlapping it enough: a silent false detection a little closer
// to where the track expected the sign, and the sign's own box reading the track's value again. The
// reading keeps the sign's identity.
TEST(SignTracker, ABoxReadingTheTracksValueContinuesItOverACloserSilentOne) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<int> ids;
  for (int f = 0; f < 10; ++f) {
    std::optional<SpeedText> r;
    if (f % 3 == 0) r = text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kStaticSign);
    tracker.update(f, {obs(300, SignKind::kStaticSign, r)}, &ids);
  }
  const int sign = ids.at(0);
  SignObservation silent = obs(300, SignKind::kStaticSign);
  silent.box.y += 28;  // IoU 0.28, centre 0.56 track sizes away
  const SignObservation reading =
      obs(330, SignKind::kStaticSign, text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kStaticSign));
  tracker.update(10, {silent, reading}, &ids);
  ASSERT_EQ(ids.size(), 2U);
  EXPECT_EQ(ids[1], sign);
  EXPECT_NE(ids[0], sign);

  // Without the text the closer box continues the track.
  SpeedConfirmConfig boxes_only;
  boxes_only.same_value_bonus = 0.0;
  SignTracker by_box(boxes_only);
  for (int f = 0; f < 10; ++f) {
    std::optional<SpeedText> r;
    if (f % 3 == 0) r = text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kStaticSign);
    by_box.update(f, {obs(300, SignKind::kStaticSign, r)}, &ids);
  }
  const int first = ids.at(0);
  by_box.update(10, {silent, reading}, &ids);
  EXPECT_EQ(ids.at(0), first);
}

TEST(SignTracker, DisagreementBlocksConfirmation) {
  SignTracker tracker(SpeedConfirmConfig{});
  for (int f = 0; f < 30; ++f) {
    std::optional<SpeedText> r;
    if (f % 2 == 0)
      r = text(f % 4 == 0 ? "SPEED LIMIT 45" : "SPEED LIMIT 65", SignColour::kWhite, SignKind::kStaticSign);
    EXPECT_TRUE(tracker.update(f, {obs(300, SignKind::kStaticSign, r)}).empty());
  }
}

// A digital sign whose LED panel is also proposed as a board (the panel alone, read by the board's line
// reader): those values are no votes, as they misread far more often (a flickered 35 read "75" at 0.81).
// Read from the sign's own crops, the same values confirm.
std::vector<SignDecision> see_digital_sign_with_values_read_as(SignKind value_crop) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<SignDecision> all;
  for (int f = 0; f < 24; ++f) {
    SignKind kind = SignKind::kDigitalSign;
    std::optional<SpeedText> r;
    if (f % 4 == 2) r = text("SPEED LIMIT", SignColour::kWhite, SignKind::kDigitalSign);
    if (f % 4 == 0) {
      kind = value_crop;
      r = text("75", value_crop == SignKind::kMessageBoard ? SignColour::kDark : SignColour::kWhite, kind);
    }
    for (auto& d : tracker.update(f, {obs(300, kind, r)})) all.push_back(d);
  }
  return all;
}

TEST(SignTracker, ADigitalSignsPanelReadAsABoardIsNoVote) {
  EXPECT_TRUE(see_digital_sign_with_values_read_as(SignKind::kMessageBoard).empty());
  const std::vector<SignDecision> own = see_digital_sign_with_values_read_as(SignKind::kDigitalSign);
  ASSERT_EQ(own.size(), 1U);
  EXPECT_EQ(own[0].value_mph, 75);
  EXPECT_EQ(own[0].source, LimitSource::kDigitalSign);
}

// A digital sign's panel holds two digits: "5" read off a "65" whose first digit flickered off is no vote,
// so two partial reads do not block the three correct ones (3/5 = 60% would fail the 80% rule).
TEST(SignTracker, SingleDigitOnADigitalSignIsNoVote) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<SignDecision> all;
  const std::array<const char*, 5> reads = {"SPEED LIMIT 65", "SPEED LIMIT 5", "SPEED LIMIT 65", "5",
                                            "SPEED LIMIT 65"};
  for (int f = 0; f < 20; ++f) {
    std::optional<SpeedText> r;
    if (f % 4 == 0)
      r = text(reads[static_cast<std::size_t>(f / 4)], SignColour::kWhite, SignKind::kDigitalSign);
    for (auto& d : tracker.update(f, {obs(300, SignKind::kDigitalSign, r)})) all.push_back(d);
  }
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].value_mph, 65);
  EXPECT_EQ(all[0].source, LimitSource::kDigitalSign);

  // A board's "5 MPH" (a "25 MPH" phase with its first digit lost) is no vote either, SPEED LIMIT phase or
  // not.
  SignTracker board(SpeedConfirmConfig{});
  for (int f = 0; f < 20; ++f) {
    std::optional<SpeedText> r;
    if (f % 2 == 0)
      r = text(f % 4 == 0 ? "SPEED LIMIT" : "5 MPH", SignColour::kDark, SignKind::kMessageBoard);
    EXPECT_TRUE(board.update(f, {obs(300, SignKind::kMessageBoard, r)}).empty());
  }

  // On a static sign a single digit votes (5 mph is a legal limit) unless a value ending in it was read at
  // least as often on the same sign: then it is that value with its first digit lost, and no vote.
  SignTracker fixed(two_readings());
  const std::vector<SignDecision> decided = see_static_sign_read(fixed, reads);
  ASSERT_EQ(decided.size(), 1U);
  EXPECT_EQ(decided[0].value_mph, 65);
  EXPECT_EQ(decided[0].reason, "static_sign tracked 15 frames, 2/2 readings agree");
}

// One box that shows a dark panel (headlight glare at night, a loose box over dark background) makes an
// R2-1's track digital, so its bare numerals need the legend; its limit is still that of a printed sign.
// A digital sign is reported as one when it was seen as one in most of its frames of 30 px or more: smaller,
// the dark-panel test flickers with the LEDs.
TEST(SignTracker, ALimitIsReportedAsTheSignTypeItsSignWasSeenAsMost) {
  const auto decide = [](int digital_from, int digital_to, int small_until = 0) {
    SignTracker tracker(SpeedConfirmConfig{});
    std::vector<SignDecision> all;
    for (int f = 0; f < 20; ++f) {
      const SignKind kind = f >= digital_from && f < digital_to ? SignKind::kDigitalSign : SignKind::kR2_1;
      const float height = f < small_until ? 25.0F : 35.0F;
      std::optional<SpeedText> r;
      if (f % 4 == 0) r = text("SPEED LIMIT 45", SignColour::kWhite, kind);
      for (auto& d : tracker.update(f, {{cv::Rect2f(300, 100, 0.8F * height, height), kind, r, 0.9F}}))
        all.push_back(d);
    }
    return all;
  };
  const auto r2_1 = decide(3, 5);
  ASSERT_EQ(r2_1.size(), 1U);
  EXPECT_EQ(r2_1[0].value_mph, 45);
  EXPECT_EQ(r2_1[0].source, LimitSource::kStaticSign) << "2 of 15 boxes digital";
  EXPECT_EQ(r2_1[0].reason, "static_sign tracked 15 frames, 4/4 readings agree");

  const auto digital = decide(4, 20);
  ASSERT_EQ(digital.size(), 1U);
  EXPECT_EQ(digital[0].source, LimitSource::kDigitalSign) << "11 of 15 boxes digital";
  EXPECT_EQ(digital[0].reason, "digital_sign tracked 15 frames, 4/4 readings agree");

  const auto small_then_digital = decide(10, 20, 10);
  ASSERT_EQ(small_then_digital.size(), 1U);
  EXPECT_EQ(small_then_digital[0].source, LimitSource::kDigitalSign)
      << "printed in 10 frames, but all under 30 px";
}

// A 5 mph sign read "15" once (a stray edge read as "1") stays a 5: the single digit is read more often.
TEST(SignTracker, FiveMphSignWithOneStrayLeadingDigitStaysFive) {
  SignTracker tracker(SpeedConfirmConfig{});
  const std::vector<SignDecision> all = see_static_sign_read(
      tracker, {"SPEED LIMIT 5", "SPEED LIMIT 5", "SPEED LIMIT 15", "SPEED LIMIT 5", "SPEED LIMIT 5"});
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].value_mph, 5);
  EXPECT_EQ(all[0].reason, "static_sign tracked 17 frames, 4/5 readings agree");
}

// Glare (dev degraded seed 22): a sign found by the full-frame pass is of unknown type, and its legend is
// mostly garbled around a clean value. Readings of the value it was read with SPEED LIMIT count.
TEST(SignTracker, GarbledLegendReadsCountForTheValueReadWithTheLegend) {
  SignTracker tracker(SpeedConfirmConfig{});
  const std::vector<SignDecision> all =
      see_static_sign_read(tracker, {"ZONE 70", "SEELO LMI 70", "MA 70", "SPEED LIMIT 70", "UMI 70"});
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].value_mph, 70);
  EXPECT_EQ(all[0].cls, ReadingClass::kRegulatory);
  EXPECT_EQ(all[0].frame, 14);
  EXPECT_EQ(all[0].reason, "static_sign tracked 15 frames, 4/4 readings agree");
}

TEST(SignTracker, ValuesWithoutAnyLegendOnASignOfUnknownTypeAreNoLimit) {
  SignTracker tracker(SpeedConfirmConfig{});
  EXPECT_TRUE(see_static_sign_read(tracker, {"ZONE 70", "MA 70", "P 70", "UMI 70", "70"}).empty());
}

// An R2-4a reads SPEED LIMIT 65 over MINIMUM 40: a crop of its lower half reads "40" alone. That value
// was never read with the legend, so, read unsure (as here), it is no vote against the 65 either.
TEST(SignTracker, AValueNeverReadWithTheLegendIsNoVote) {
  SignTracker tracker(two_readings());
  const std::vector<SignDecision> all =
      see_static_sign_read(tracker, {"SPEED LIMIT 65", "40", "40", "40", "SPEED LIMIT 65"});
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].value_mph, 65);
  EXPECT_EQ(all[0].reason, "static_sign tracked 17 frames, 2/2 readings agree");
}

// A glared digital 40 whose face is read as print (dev degraded seed 18): its numerals alone read 40, and
// its face SPEED LIMIT 45. Read sure, a value never read with the legend is a reading that disagrees, and
// 3 of 5 are short of the 80% rule; read unsure it is no vote, as on the R2-4a above.
TEST(SignTracker, ASureValueNeverReadWithTheLegendDisagrees) {
  const std::array<const char*, 5> reads = {"40", "45", "SPEED LIMIT 45", "45", "40"};
  SignTracker sure(SpeedConfirmConfig{});
  EXPECT_TRUE(see_static_sign_read(sure, reads, {0.86F, 0.9F, 0.9F, 0.9F, 0.86F}).empty());
  SignTracker unsure(SpeedConfirmConfig{});
  const std::vector<SignDecision> all = see_static_sign_read(unsure, reads, {0.3F, 0.9F, 0.9F, 0.9F, 0.3F});
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].value_mph, 45);
  EXPECT_EQ(all[0].reason, "static_sign tracked 15 frames, 3/3 readings agree");
}

// A track that reads nothing of a speed sign twice in a row has most likely moved to a box beside its sign
// (unseen mixed seed 735): it confirms nothing until it reads the sign again.
TEST(SignTracker, TwoSilentReadingsHoldConfirmationUntilTheSignIsReadAgain) {
  const std::array<const char*, 5> reads = {"SPEED LIMIT 60", "SPEED LIMIT 60", "", "H", "SPEED LIMIT 60"};
  SignTracker tracker(two_readings());
  const std::vector<SignDecision> held = see_static_sign_read(tracker, reads);
  ASSERT_EQ(held.size(), 1U);
  EXPECT_EQ(held[0].value_mph, 60);
  EXPECT_EQ(held[0].frame, 16) << "not at frame 14, after the two silent readings";
  SpeedConfirmConfig off = two_readings();
  off.max_silent_reads = 0;
  SignTracker unheld(off);
  const std::vector<SignDecision> at_once = see_static_sign_read(unheld, reads);
  ASSERT_EQ(at_once.size(), 1U);
  EXPECT_EQ(at_once[0].frame, 14);
}

// A sign seen 14 frames (one short of the rule) and then gone: an object appearing 20 frames later beside
// where it was must not continue its track and lift it over 15 frames.
TEST(SignTracker, StaleTrackIsNotContinuedByANearbyObject) {
  SignTracker tracker(SpeedConfirmConfig{});
  see_digital_sign(tracker, 14, 4, "SPEED LIMIT 45");
  for (int f = 34; f < 40; ++f)
    EXPECT_TRUE(tracker.update(f, {obs(325, SignKind::kR2_1)}).empty()) << "frame " << f;
  EXPECT_EQ(tracker.track_count(), 2U);
}

TEST(SignTracker, StaleTrackIsNotContinuedWhereItsMotionWouldHaveTakenIt) {
  // A sign moving right 8 px a frame, last seen at x 404, then gone for 13 frames (it left the frame).
  SignTracker tracker(SpeedConfirmConfig{});
  see_digital_sign(tracker, 14, 4, "SPEED LIMIT 45", 8.0F);
  // Another digital sign (the same kind, so only the box decides) where the extrapolated box of the track
  // lies (x 444), clear of its last box.
  for (int f = 26; f < 32; ++f)
    EXPECT_TRUE(tracker.update(f, {obs(444, SignKind::kDigitalSign)}).empty()) << "frame " << f;
  EXPECT_EQ(tracker.track_count(), 2U);
}

TEST(SignTracker, StaleTrackIsNotContinuedByAnotherKindOfProposalInItsPlace) {
  SignTracker tracker(SpeedConfirmConfig{});
  see_digital_sign(tracker, 12, 3, "SPEED LIMIT 35");
  for (int f = 30; f < 36; ++f)
    EXPECT_TRUE(tracker.update(f, {obs(302, SignKind::kR2_1)}).empty()) << "frame " << f;
  EXPECT_EQ(tracker.track_count(), 2U);
}

TEST(SignTracker, AStaleTrackDoesNotTakeTheBoxOfAFreshOne) {
  // A sign approached at 6 px a frame passes in front of an object whose track has not been seen for 15
  // frames. At frame 18 the sign's proposal is larger (jitter) and overlaps the object's last box (IoU 0.93)
  // more than the sign's own extrapolated box (IoU 0.62).
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<int> ids;
  tracker.update(0, {SignObservation{cv::Rect2f(320, 96, 50, 60), SignKind::kStaticSign, std::nullopt, 0.9F}},
                 &ids);
  const int object = ids.at(0);
  const std::vector<cv::Rect2f> sign_boxes = {{300, 100, 40, 50}, {306, 100, 40, 50}, {312, 100, 40, 50},
                                              {316, 96, 52, 62},  {324, 100, 40, 50}, {330, 100, 40, 50}};
  int sign = -1;
  for (std::size_t k = 0; k < sign_boxes.size(); ++k) {
    tracker.update(15 + static_cast<std::int64_t>(k),
                   {SignObservation{sign_boxes[k], SignKind::kDigitalSign, std::nullopt, 0.9F}}, &ids);
    if (k == 0) sign = ids.at(0);
    EXPECT_EQ(ids.at(0), sign) << "frame " << 15 + k;
  }
  EXPECT_NE(sign, object);
}

// An approached digital sign (5% larger and 8 px further right each frame) whose proposal in one frame is
// misplaced by 0.3 of its width and 0.6 of its height: inside the centre gate, so it continues the track,
// but it must not carry the track away. The sign's next boxes continue the same track, which confirms.
TEST(SignTracker, OneMisplacedBoxDoesNotSplitTheSignsTrack) {
  SignTracker tracker(SpeedConfirmConfig{});
  const auto sign_box = [](int f) {
    const float h = 40.0F * std::pow(1.05F, static_cast<float>(f)), w = 0.7F * h;
    return cv::Rect2f(600.0F + 8.0F * static_cast<float>(f) - w / 2,
                      200.0F - 3.0F * static_cast<float>(f) - h / 2, w, h);
  };
  constexpr int kMisplaced = 9;
  std::vector<int> ids;
  std::vector<SignDecision> all;
  int sign = -1;
  for (int f = 0; f < 24; ++f) {
    cv::Rect2f box = sign_box(f);
    if (f == kMisplaced) box += cv::Point2f(0.3F * box.width, 0.6F * box.height);
    std::optional<SpeedText> r;
    if (f % 3 == 0 && f != kMisplaced) r = text("SPEED LIMIT 70", SignColour::kWhite, SignKind::kDigitalSign);
    for (auto& d : tracker.update(f, {SignObservation{box, SignKind::kDigitalSign, r, 0.9F}}, &ids))
      all.push_back(d);
    if (f == 0) sign = ids.at(0);
    if (f != kMisplaced) {
      EXPECT_EQ(ids.at(0), sign) << "frame " << f;
    }
  }
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].value_mph, 70);
  EXPECT_EQ(all[0].track_id, sign);
}

// A track on a loose LED-panel box moves, by the centre gate, to the sign's own box inside it. When both
// boxes are seen again, the track stays with the sign: the loose box matching the motion from before the move
// is only a second choice.
TEST(SignTracker, ATrackThatMovedToABoxStaysWithItWhileItIsSeen) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<int> ids;
  const cv::Rect2f loose(500, 150, 80, 80);
  for (int f = 0; f < 6; ++f)
    tracker.update(f, {SignObservation{loose, SignKind::kMessageBoard, {}, 0.9F}}, &ids);
  const int track = ids.at(0);
  tracker.update(6, {SignObservation{cv::Rect2f(540, 185, 24, 30), SignKind::kDigitalSign, {}, 0.9F}}, &ids);
  ASSERT_EQ(ids.at(0), track);  // centre 0.52 sign sizes from the loose box's, IoU 0.11
  tracker.update(7,
                 {SignObservation{loose, SignKind::kMessageBoard, {}, 0.9F},
                  SignObservation{cv::Rect2f(542, 184, 25, 31), SignKind::kDigitalSign, {}, 0.9F}},
                 &ids);
  EXPECT_EQ(ids.at(1), track);
  EXPECT_NE(ids.at(0), track);
}

// The detector misses a fast-growing sign for two frames and reports it at its old box meanwhile; in the
// second frame the sign's own box is proposed beside that box. The own box keeps the track, the old one
// continues nothing, and both frames count towards the 15 (the sign is confirmed at frame 14).
TEST(SignTracker, ACoastedBoxCountsTheFrameButTheSignsOwnBoxKeepsTheTrack) {
  SignTracker tracker(SpeedConfirmConfig{});
  const auto sign_box = [](int f) {
    const float h = 40.0F * std::pow(1.06F, static_cast<float>(f)), w = 0.7F * h;
    return cv::Rect2f(500.0F + 12.0F * static_cast<float>(f) - w / 2,
                      200.0F - 3.0F * static_cast<float>(f) - h / 2, w, h);
  };
  std::vector<int> ids;
  std::vector<SignDecision> all;
  int sign = -1;
  for (int f = 0; f < 18; ++f) {
    std::optional<SpeedText> r;
    if (f % 3 == 0) r = text("SPEED LIMIT 35", SignColour::kWhite, SignKind::kR2_1);
    std::vector<SignObservation> obs;
    if (f == 12 || f == 13) obs.push_back({sign_box(11), SignKind::kR2_1, {}, 0.0F, true});
    if (f != 12) obs.push_back({sign_box(f), SignKind::kR2_1, r, 0.9F});
    for (auto& d : tracker.update(f, obs, &ids)) all.push_back(d);
    if (f == 0) sign = ids.at(0);
    EXPECT_EQ(ids.back(), sign) << "frame " << f;
    if (f == 13) {
      EXPECT_EQ(ids.at(0), -1) << "the coasted box continues no track once the sign's own box has it";
    }
  }
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].value_mph, 35);
  EXPECT_EQ(all[0].track_id, sign);
  EXPECT_EQ(all[0].frame, 14);
}

TEST(SignTracker, ABoxBesideACoastedSignDoesNotTakeItsTrack) {
  // Fresh degraded seed 785: a board first proposed beside a regulatory sign the detector had just missed,
  // inside the centre gate of the sign's track but not overlapping it.
  SignTracker tracker(SpeedConfirmConfig{});
  const cv::Rect2f sign(669, 197, 35, 40), board(596, 166, 90, 46);
  const int sign_id = track_still_r2_1(tracker, sign);
  std::vector<int> ids;
  for (int f = 10; f < 12; ++f) {
    tracker.update(f, {{sign, SignKind::kR2_1, {}, 0.0F, true}, {board, SignKind::kMessageBoard, {}, 0.0F}},
                   &ids);
    ASSERT_EQ(ids.size(), 2U);
    EXPECT_EQ(ids[0], sign_id) << "frame " << f << ": the coasted box keeps the sign's track";
    EXPECT_NE(ids[1], sign_id) << "frame " << f << ": the board is another object";
    EXPECT_GE(ids[1], 0);
  }
}

TEST(SignTracker, TheSignsOwnBoxFurtherOnStillTakesItsTrackFromACoastedBox) {
  // Dev degraded seed 25: near the end of its pass an R2-1 moved on faster than its track predicted, and
  // its new box matched by the centre gate only, beside the detector's coasted box of the frame before.
  SignTracker tracker(SpeedConfirmConfig{});
  const cv::Rect2f was(700, 120, 60, 80), now(745, 105, 60, 80);
  const int sign_id = track_still_r2_1(tracker, was);
  std::vector<int> ids;
  tracker.update(10, {{was, SignKind::kR2_1, {}, 0.0F, true}, {now, SignKind::kR2_1, {}, 0.0F}}, &ids);
  ASSERT_EQ(ids.size(), 2U);
  EXPECT_EQ(ids[1], sign_id);
  EXPECT_EQ(ids[0], -1);
}

// An R2-1 without a reading drifting right by 8 px a frame: where a sign approached on the right is in frame
// f.
SignObservation sign_at(int f) {
  return SignObservation{cv::Rect2f(300.0F + 8.0F * static_cast<float>(f), 100, 40, 50), SignKind::kR2_1,
                         std::nullopt, 0.0F};
}

// Live sources: OCR runs behind the frame loop, so a reading arrives 10-30 frames after its crop was taken,
// when the sign has moved on. It counts for the track its candidate was on, whatever its box; it neither
// counts a frame nor starts a track.
TEST(SignTracker, ALateReadingCountsForTheTrackItsCandidateWasOn) {
  SignTracker tracker(two_readings());
  std::vector<int> ids;
  int sign = -1;
  for (int f = 0; f < 20; ++f) {
    EXPECT_TRUE(tracker.update(f, {sign_at(f)}, &ids).empty());
    sign = ids.at(0);
  }
  std::vector<SignDecision> all;
  for (int f = 20; f < 23; ++f) {
    // Taken 15 frames ago, 120 px behind the sign's box now.
    SignObservation late{sign_at(f - 15).box, SignKind::kR2_1,
                         text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kR2_1), 0.9F};
    late.read_for_track = sign;
    SignObservation gone = late;
    gone.read_for_track = sign + 100;  // a track that has ended
    for (auto& d : tracker.update(f, {sign_at(f), late, gone}, &ids)) all.push_back(d);
    ASSERT_EQ(ids.size(), 3U);
    EXPECT_EQ(ids[0], sign);
    EXPECT_EQ(ids[1], sign);
    EXPECT_EQ(ids[2], -1);
  }
  EXPECT_EQ(tracker.track_count(), 1U);
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].value_mph, 45);
  EXPECT_EQ(all[0].track_id, sign);
  EXPECT_EQ(all[0].frame, 21);  // the second reading
}

// The sign has left the frame when its readings arrive: the track remembers where and when it last saw
// the sign, and the decision is placed where and when its value was last read (the late crop's frame).
TEST(SignTracker, ALateDecisionIsPlacedWhereItsValueWasLastRead) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<int> ids;
  for (int f = 0; f < 20; ++f) tracker.update(f, {sign_at(f)}, &ids);
  const int sign = ids.at(0);
  std::vector<SignDecision> all;
  for (int f = 20; f < 26; ++f) {
    SignObservation late{sign_at(f - 15).box, SignKind::kR2_1,
                         text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kR2_1), 0.9F};
    late.read_for_track = sign;
    late.read_in = f - 15;
    for (auto& d : tracker.update(f, {late}, &ids)) all.push_back(d);
  }
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].box_frame, all[0].frame - 15);
  EXPECT_EQ(all[0].box, sign_at(static_cast<int>(all[0].box_frame)).box);
  const auto seen = tracker.last_seen(sign);
  ASSERT_TRUE(seen.has_value());
  EXPECT_EQ(seen->frame, 19);
  EXPECT_EQ(seen->box, sign_at(19).box);
  EXPECT_FALSE(tracker.last_seen(sign + 100).has_value());
}

// A box beside the sign continues its track after the last reading (it keeps within the centre gate) and
// gives it its 15th frame: the decision is placed where the value was read, not on that box.
TEST(SignTracker, ADecisionIsPlacedWhereItsValueWasReadNotOnTheTracksLatestBox) {
  SignTracker tracker(two_readings());
  std::vector<int> ids;
  const SpeedText limit = text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kR2_1);
  for (int f = 0; f < 10; ++f)
    EXPECT_TRUE(tracker.update(f, {obs(300, SignKind::kR2_1, limit)}, &ids).empty());
  const int sign = ids.at(0);
  std::vector<SignDecision> all;
  for (int f = 10; f < 16; ++f) {
    const SignObservation beside{cv::Rect2f(305.0F, 100.0F + 8.0F * static_cast<float>(f - 9), 40, 50),
                                 SignKind::kR2_1, std::nullopt, 0.0F};
    for (auto& d : tracker.update(f, {beside}, &ids)) all.push_back(d);
    ASSERT_EQ(ids.at(0), sign) << "the box beside the sign continues its track in frame " << f;
  }
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].frame, 14);
  EXPECT_EQ(all[0].box_frame, 9);
  EXPECT_EQ(all[0].box, obs(300, SignKind::kR2_1).box);
}

// Live sources read a few crops a second: a track whose crops read nothing gives its turn to the others
// until its sign has grown enough to look different, and so does a sign whose value is confirmed.
TEST(SignTracker, ATrackThatReadNothingIsReadAgainOnceItsSignHasGrown) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<int> ids;
  const auto at = [](float height, std::optional<SpeedText> r = std::nullopt) {
    return SignObservation{cv::Rect2f(300, 100, 0.8F * height, height), SignKind::kR2_1, std::move(r), 0.5F};
  };
  const SpeedText nothing = text("", SignColour::kWhite, SignKind::kR2_1);
  const SpeedText garbage = text("\u4e2d", SignColour::kWhite, SignKind::kR2_1);  // a stray CJK glyph
  tracker.update(0, {at(40)}, &ids);
  const int sign = ids.at(0);
  EXPECT_TRUE(tracker.worth_reading(sign, 40, 2, 1.25)) << "never read";
  tracker.update(1, {at(40, nothing)}, &ids);
  EXPECT_TRUE(tracker.worth_reading(sign, 40, 2, 1.25)) << "one empty reading is not yet a pattern";
  tracker.update(2, {at(40, garbage)}, &ids);
  ASSERT_EQ(ids.at(0), sign);
  EXPECT_FALSE(tracker.worth_reading(sign, 40, 2, 1.25));
  EXPECT_FALSE(tracker.worth_reading(sign, 49, 2, 1.25));
  EXPECT_TRUE(tracker.worth_reading(sign, 50, 2, 1.25)) << "grown by a quarter since the last reading";
  EXPECT_TRUE(tracker.worth_reading(sign, 32, 2, 1.25)) << "a box as much smaller is another crop";
  EXPECT_FALSE(tracker.worth_reading(sign, 33, 2, 1.25));
  EXPECT_TRUE(tracker.worth_reading(sign, 40, 3, 1.25)) << "a third empty reading asked for";
  tracker.update(3, {at(50, text("ROAD WORK AHEAD", SignColour::kOrange, SignKind::kR2_1))}, &ids);
  EXPECT_TRUE(tracker.worth_reading(sign, 50, 2, 1.25)) << "text found: read on";
  tracker.update(4, {at(50, nothing)}, &ids);
  tracker.update(5, {at(50, nothing)}, &ids);
  EXPECT_FALSE(tracker.worth_reading(sign, 50, 2, 1.25));
  EXPECT_TRUE(tracker.worth_reading(sign + 100, 50, 2, 1.25)) << "no such track: read it";

  SignTracker confirming(SpeedConfirmConfig{});
  std::vector<SignDecision> decisions;
  int limit = -1;
  for (int f = 0; f < 20 && decisions.empty(); ++f) {
    decisions =
        confirming.update(f, {at(60, text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kR2_1))}, &ids);
    limit = ids.at(0);
    EXPECT_TRUE(decisions.empty() == confirming.worth_reading(limit, 60, 2, 1.25)) << "frame " << f;
  }
  ASSERT_EQ(decisions.size(), 1U);
  EXPECT_FALSE(confirming.worth_reading(limit, 60, 2, 1.25)) << "confirmed: read again only once grown";
  EXPECT_TRUE(confirming.worth_reading(limit, 75, 2, 1.25));
}

// A board's face changes with its phases and its LEDs' flicker: lit lines read as noise at one size can
// read as its value at the same size a moment later, so only crops in which the board's line reader found
// no lines at all leave it out.
TEST(SignTracker, ABoardWhoseLinesReadAsNoiseIsReadAgainAtTheSameSize) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<int> ids;
  const auto at = [](std::optional<SpeedText> r = std::nullopt, bool lines = false) {
    SignObservation o{cv::Rect2f(300, 100, 80, 40), SignKind::kMessageBoard, std::move(r), 0.5F};
    o.board_lines = lines;
    return o;
  };
  const SpeedText noise = text("\u5409 TM", SignColour::kDark, SignKind::kMessageBoard);
  const SpeedText nothing = text("", SignColour::kDark, SignKind::kMessageBoard);
  tracker.update(0, {at()}, &ids);
  const int board = ids.at(0);
  tracker.update(1, {at(noise, true)}, &ids);
  tracker.update(2, {at(noise, true)}, &ids);
  ASSERT_EQ(ids.at(0), board);
  EXPECT_TRUE(tracker.worth_reading(board, 40, 2, 1.25)) << "its lines were read twice, as noise";
  tracker.update(3, {at(nothing)}, &ids);
  tracker.update(4, {at(nothing)}, &ids);
  EXPECT_FALSE(tracker.worth_reading(board, 40, 2, 1.25)) << "twice no lines at all";
  tracker.update(5, {at(noise, false)}, &ids);
  EXPECT_FALSE(tracker.worth_reading(board, 40, 2, 1.25)) << "noise not from a board's lines";
}

// Two agreeing readings confirm when the value of one of them was read confidently, otherwise it
// takes three. A 30 px digital 30 read "35" at 0.50 and 0.69 had confirmed 35 on a paced drive before its
// 0.89 "30" came. The value's own characters decide, not the reading's mean: a paced unseen digital 60 read
// "SPEED LIMIT S0" at 0.88, the S at 0.23.
TEST(SignTracker, TwoUnsureReadingsWaitForAThird) {
  SpeedConfirmConfig rules;
  rules.min_readings = 3;
  rules.min_confident_readings = 2;
  rules.confident_reading = 0.75;
  struct Read {
    int frame;
    float line_confidence;
    float value_confidence;
  };
  const auto see = [&](const std::vector<Read>& reads, int value_read_last = 35) {
    SignTracker tracker(rules);
    std::vector<SignDecision> all;
    for (int f = 0; f < 40; ++f) {
      std::optional<SpeedText> r;
      float conf = 0.0F;
      for (std::size_t k = 0; k < reads.size(); ++k)
        if (f == reads[k].frame) {
          const bool last = k + 1 == reads.size();
          r = text(last && value_read_last == 30 ? "SPEED LIMIT 30" : "SPEED LIMIT 35", SignColour::kWhite,
                   SignKind::kDigitalSign);
          r->value_confidence = reads[k].value_confidence;
          conf = reads[k].line_confidence;
        }
      for (auto& d : tracker.update(f, {obs(300, SignKind::kDigitalSign, r, conf)})) all.push_back(d);
    }
    return all;
  };
  EXPECT_TRUE(see({{16, 0.50F, 0.50F}, {20, 0.69F, 0.69F}}).empty()) << "two unsure readings";
  EXPECT_TRUE(see({{16, 0.50F, 0.50F}, {20, 0.69F, 0.69F}, {24, 0.89F, 0.89F}}, 30).empty())
      << "and the third disagrees";
  const auto third = see({{16, 0.50F, 0.50F}, {20, 0.69F, 0.69F}, {24, 0.30F, 0.30F}});
  ASSERT_EQ(third.size(), 1U) << "three agreeing readings, however unsure";
  EXPECT_EQ(third[0].frame, 24);
  const auto sure = see({{16, 0.50F, 0.50F}, {20, 0.70F, 0.80F}});
  ASSERT_EQ(sure.size(), 1U) << "the value of one of two is confident, though its line is not";
  EXPECT_EQ(sure[0].value_mph, 35);
  EXPECT_EQ(sure[0].frame, 20);
  EXPECT_TRUE(see({{16, 0.88F, 0.23F}, {20, 0.90F, 0.60F}}).empty()) << "confident lines, unsure values";
  rules.min_confident_readings = 0;
  EXPECT_TRUE(see({{16, 0.95F, 0.95F}, {20, 0.99F, 0.99F}}).empty())
      << "0: three readings, however confident";
}

/// An R2-1 seen frames 0-24 and read on frames 4, 8, ... as reads[k] (text, value confidence): the decisions.
std::vector<SignDecision> see_r2_1_read(const SpeedConfirmConfig& rules,
                                        const std::vector<std::pair<const char*, float>>& reads) {
  SignTracker tracker(rules);
  std::vector<SignDecision> all;
  for (int f = 0; f < 25; ++f) {
    std::optional<SpeedText> r;
    const std::size_t k = static_cast<std::size_t>(f / 4);
    if (f % 4 == 0 && f > 0 && k <= reads.size()) {
      r = text(reads[k - 1].first, SignColour::kWhite, SignKind::kR2_1);
      r->value_confidence = reads[k - 1].second;
    }
    for (auto& d : tracker.update(f, {obs(300, SignKind::kR2_1, r)})) all.push_back(d);
  }
  return all;
}

TEST(SignTracker, UnsureMisreadsDoNotOutvoteSureReadings) {
  SpeedConfirmConfig rules;
  rules.min_readings = 3;
  // Unseen degraded seed 797's night R2-1 40, read in this order.
  const std::vector<std::pair<const char*, float>> night = {{"SPEED LIMIT 20", 0.60F},
                                                            {"SPEED LIMIT 20", 0.73F},
                                                            {"SPEED LIMIT 40", 0.998F},
                                                            {"SPEED LIMIT 40", 0.998F},
                                                            {"SPEED LIMIT 40", 0.999F}};
  const auto held = see_r2_1_read(rules, night);
  ASSERT_EQ(held.size(), 1U) << "3/5 readings, but 3/3 sure ones";
  EXPECT_EQ(held[0].value_mph, 40);
  EXPECT_EQ(held[0].frame, 20) << "at its third reading of 40";

  auto sure_misread = night;
  sure_misread[1].second = 0.90F;
  EXPECT_TRUE(see_r2_1_read(rules, sure_misread).empty()) << "a sure 20 among them: 3/4 sure ones";

  EXPECT_TRUE(see_r2_1_read(rules, {{"SPEED LIMIT 20", 0.60F},
                                    {"SPEED LIMIT 20", 0.73F},
                                    {"SPEED LIMIT 40", 0.998F},
                                    {"SPEED LIMIT 40", 0.40F},
                                    {"SPEED LIMIT 40", 0.50F}})
                  .empty())
      << "only one sure reading of 40";

  rules.min_sure_readings = 0;
  EXPECT_TRUE(see_r2_1_read(rules, night).empty()) << "the paper's rule over all readings";
}

// The frame of the first decision on an R2-1 standing at x 300, seen in the frames `seen` accepts, read
// SPEED LIMIT 45 on every 4th frame it is seen in; -1 for none in frames 0-39.
int first_decision_frame(int coast_frames, const std::function<bool(int)>& seen) {
  SpeedConfirmConfig rules;
  rules.coast_frames = coast_frames;
  SignTracker tracker(rules);
  for (int f = 0; f < 40; ++f) {
    if (!seen(f)) continue;
    std::optional<SpeedText> r;
    if (f % 4 == 0) r = text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kR2_1);
    if (!tracker.update(f, {obs(300, SignKind::kR2_1, r)}).empty()) return f;
  }
  return -1;
}

// A night R2-1 without a box in every fourth frame is still tracked through those frames: seen in 12 of
// frames 0-14, it confirms at frame 14 like a sign seen in every frame, not at its 15th box (frame 18). A
// gap longer than coast_frames counts one frame: seen in frames 0-7 and from 18 on, its 15th tracked frame
// is 24. With the gap counted, it waits for its third reading (frame 20).
TEST(SignTracker, ASignMissedForAFrameIsStillTracked) {
  const auto every_fourth_missed = [](int f) { return f % 4 != 3; };
  EXPECT_EQ(first_decision_frame(5, every_fourth_missed), 14);
  EXPECT_EQ(first_decision_frame(0, every_fourth_missed), 18);
  const auto ten_missed = [](int f) { return f < 8 || f >= 18; };
  EXPECT_EQ(first_decision_frame(5, ten_missed), 24);
  EXPECT_EQ(first_decision_frame(10, ten_missed), 20);
}

TEST(SignTracker, ShortSightingYieldsNoLimit) {
  SignTracker tracker(SpeedConfirmConfig{});
  for (int f = 0; f < 10; ++f)
    EXPECT_TRUE(tracker
                    .update(f, {obs(300, SignKind::kStaticSign,
                                    text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kStaticSign))})
                    .empty());
}

/// An R2-1 tracked frames 0-11 at x 300 and read `first` on frames 3, 7 and 11, missed by the detector until
/// `gap` frames later, then seen 10 frames at x 300 + `shift` (a new track: the old one is stale and the
/// boxes do not overlap) and read `second` on its 3rd and 7th frame. The decisions made, and the second
/// track's id. The first track's boxes are proposed as `first_kind`.
std::pair<std::vector<SignDecision>, int> see_sign_over_two_tracks(const SpeedConfirmConfig& rules,
                                                                   const char* first, const char* second,
                                                                   int gap = 14, float shift = 45.0F,
                                                                   SignKind first_kind = SignKind::kR2_1) {
  SignTracker tracker(rules);
  std::vector<SignDecision> all;
  std::vector<int> ids;
  const auto read = [](const char* s) -> std::optional<SpeedText> {
    return text(s, SignColour::kWhite, SignKind::kR2_1);
  };
  for (int f = 0; f < 12; ++f)
    for (auto& d : tracker.update(f, {obs(300, first_kind, f % 4 == 3 ? read(first) : std::nullopt)}))
      all.push_back(d);
  int second_track = -1;
  for (int k = 0; k < 10; ++k) {
    const int f = 11 + gap + k;
    for (auto& d : tracker.update(
             f, {obs(300 + shift, SignKind::kR2_1, k % 4 == 2 ? read(second) : std::nullopt)}, &ids))
      all.push_back(d);
    second_track = ids.at(0);
  }
  return {all, second_track};
}

TEST(SignTracker, ASignsReadingsSplitOverTwoTracksArePooled) {
  SpeedConfirmConfig rules;
  rules.min_readings = 3;
  const auto [pooled, second] = see_sign_over_two_tracks(rules, "SPEED LIMIT 65", "SPEED LIMIT 65");
  ASSERT_EQ(pooled.size(), 1U) << "12 + 10 frames, 5 agreeing readings";
  EXPECT_EQ(pooled[0].value_mph, 65);
  EXPECT_EQ(pooled[0].cls, ReadingClass::kRegulatory);
  EXPECT_EQ(pooled[0].track_id, second) << "the decision names the track that sees the sign";
  EXPECT_EQ(pooled[0].frame, 11 + 14 + 2) << "at the first reading of the second track: 15 frames, 4 reads";

  rules.link_gap_frames = 0;
  EXPECT_TRUE(see_sign_over_two_tracks(rules, "SPEED LIMIT 65", "SPEED LIMIT 65").first.empty())
      << "unlinked, neither track is seen 15 frames";
}

TEST(SignTracker, ASignProposedAsAnotherKindOnItsFirstTrackIsStillPooled) {
  SpeedConfirmConfig rules;
  rules.min_readings = 3;
  const auto [pooled, second] =
      see_sign_over_two_tracks(rules, "SPEED LIMIT 65", "SPEED LIMIT 65", 14, 45.0F, SignKind::kDigitalSign);
  ASSERT_EQ(pooled.size(), 1U);
  EXPECT_EQ(pooled[0].value_mph, 65);
  EXPECT_EQ(pooled[0].source, LimitSource::kStaticSign) << "the kind of the track that sees the sign";
}

TEST(SignTracker, TracksArePooledOnlyWhenTheyReadTheSameValueNearby) {
  SpeedConfirmConfig rules;
  rules.min_readings = 2;
  EXPECT_TRUE(see_sign_over_two_tracks(rules, "SPEED LIMIT 45", "SPEED LIMIT 65").first.empty())
      << "another value: another sign (an R2-1 and the limit after it)";
  EXPECT_TRUE(see_sign_over_two_tracks(rules, "SPEED LIMIT 65", "SPEED LIMIT 65", 14, 200.0F).first.empty())
      << "four sign sizes away";
  EXPECT_TRUE(see_sign_over_two_tracks(rules, "SPEED LIMIT 65", "SPEED LIMIT 65", 25).first.empty())
      << "seen again after 25 frames";
  EXPECT_EQ(see_sign_over_two_tracks(rules, "SPEED LIMIT 65", "SPEED LIMIT 65", 20).first.size(), 1U)
      << "after 20";
}

TEST(SignTracker, TwoSignsKeepSeparateIdentities) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<int> ids;
  tracker.update(0, {obs(100, SignKind::kStaticSign), obs(600, SignKind::kStaticSign)}, &ids);
  const auto first = ids;
  tracker.update(1, {obs(603, SignKind::kStaticSign), obs(104, SignKind::kStaticSign)}, &ids);
  ASSERT_EQ(ids.size(), 2U);
  EXPECT_EQ(ids[0], first[1]);
  EXPECT_EQ(ids[1], first[0]);
}

TEST(SignTracker, MessageBoardPhasesVote) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<SignDecision> all;
  // Phase 1 "SPEED LIMIT", phase 2 "45 MPH"; one read of phase 2 is damaged.
  const char* phases[] = {"SPEED LIMIT", "45 MPH", "SPEED LIMIT", "45 MPH",
                          "SPEED LIMIT", "65 MPH", "45 MPH"};
  int f = 0;
  for (const char* p : phases) {
    auto d = tracker.update(
        f++, {obs(300, SignKind::kMessageBoard, text(p, SignColour::kDark, SignKind::kMessageBoard), 0.7F)});
    all.insert(all.end(), d.begin(), d.end());
  }
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all.back().value_mph, 45);
  EXPECT_EQ(all.back().cls, ReadingClass::kRegulatory);
  EXPECT_EQ(all.back().source, LimitSource::kMessageBoard);
}

/// A board tracked frames 0-5 at x 300 and read `first` each frame, missed until frame 14, then seen frames
/// 14-19 at x 345 (a new track of its family) as `second_kind` and read `second` each frame.
std::vector<SignDecision> see_board_over_two_tracks(const char* first, const char* second,
                                                    SignKind second_kind = SignKind::kMessageBoard) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<SignDecision> all;
  const auto read = [](const char* s, SignKind kind) { return text(s, SignColour::kDark, kind); };
  for (int f = 0; f < 6; ++f)
    for (auto& d :
         tracker.update(f, {obs(300, SignKind::kMessageBoard, read(first, SignKind::kMessageBoard), 0.8F)}))
      all.push_back(d);
  for (int f = 14; f < 20; ++f)
    for (auto& d : tracker.update(f, {obs(345, second_kind, read(second, second_kind), 0.8F)}))
      all.push_back(d);
  return all;
}

// A board's value phase read on one track and its SPEED LIMIT phase on the next (the box jumped between
// them, unseen degraded seed 792) is the board's limit, whichever phase came first.
TEST(SignTracker, ABoardsPhasesSplitOverTwoTracksOfItsFamilyVoteTogether) {
  for (const auto& [first, second] :
       {std::pair{"40 MPH", "SPEED LIMIT"}, std::pair{"SPEED LIMIT", "40 MPH"}}) {
    const auto decided = see_board_over_two_tracks(first, second);
    ASSERT_EQ(decided.size(), 1U) << first << " then " << second;
    EXPECT_EQ(decided[0].value_mph, 40);
    EXPECT_EQ(decided[0].cls, ReadingClass::kRegulatory);
    EXPECT_EQ(decided[0].source, LimitSource::kMessageBoard);
  }
  EXPECT_TRUE(see_board_over_two_tracks("40 MPH", "40 MPH").empty()) << "no phase said SPEED LIMIT";
  EXPECT_TRUE(see_board_over_two_tracks("40 MPH", "SPEED LIMIT", SignKind::kR2_1).empty())
      << "an R2-1's legend next to the board is not the board's";
}

// A short board pass: SPEED LIMIT read six times, its value once at 0.88, under the one clean reading a
// value needs (board_min_value_weight 0.9). Its digits read surer than its line make it that reading.
std::vector<SignDecision> board_read_once_at(float value_confidence) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<SignDecision> all;
  for (int f = 0; f < 7; ++f) {
    SpeedText r = text(f == 0 ? "35 MPH" : "SPEED LIMIT", SignColour::kDark, SignKind::kMessageBoard);
    if (f == 0) r.value_confidence = value_confidence;
    for (auto& d : tracker.update(f, {obs(300, SignKind::kMessageBoard, r, f == 0 ? 0.88F : 0.99F)}))
      all.push_back(d);
  }
  return all;
}

TEST(SignTracker, ABoardValueWeighsWhatItsDigitsAreSureOf) {
  const auto sure = board_read_once_at(0.97F);
  ASSERT_EQ(sure.size(), 1U);
  EXPECT_EQ(sure[0].value_mph, 35);
  EXPECT_EQ(sure[0].cls, ReadingClass::kRegulatory);
  EXPECT_EQ(sure[0].box_frame, 0) << "placed where the value was read";
  EXPECT_TRUE(board_read_once_at(0.6F).empty()) << "unsure digits weigh the line's 0.88";
}

// A sign the proposals missed is predicted where its motion puts it: its centre moved 10 px and its size
// grew 4% a frame.
TEST(SignTracker, PredictsWhereAMissedSignShouldBe) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<int> ids;
  const auto box_at = [](int f) {
    const float h = 50.0F * std::pow(1.04F, static_cast<float>(f));
    return cv::Rect2f(320.0F + 10.0F * static_cast<float>(f) - h / 2, 125.0F - h / 2, h, h);
  };
  const SpeedText limit = text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kR2_1);
  for (int f = 0; f < 5; ++f) tracker.update(f, {{box_at(f), SignKind::kR2_1, limit, 0.9F}}, &ids);
  const int id = ids.at(0);
  EXPECT_TRUE(tracker.predictions(4, 5).empty()) << "seen in this frame";
  const auto missed = tracker.predictions(6, 5);
  ASSERT_EQ(missed.size(), 1U);
  EXPECT_EQ(missed[0].track_id, id);
  EXPECT_EQ(missed[0].kind, SignKind::kR2_1);
  const cv::Rect2f expected = box_at(6);
  EXPECT_NEAR(missed[0].box.x, expected.x, 0.5F);
  EXPECT_NEAR(missed[0].box.y, expected.y, 0.5F);
  EXPECT_NEAR(missed[0].box.height, expected.height, 0.5F);
  EXPECT_EQ(tracker.predictions(9, 5).size(), 1U);
  EXPECT_TRUE(tracker.predictions(10, 5).empty()) << "missed for longer than max_gap";
}

TEST(SignTracker, PredictsOnlyATrackThatReadItsSignAndCanStillConfirm) {
  const SpeedText limit = text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kR2_1);
  const SpeedText nothing = text("", SignColour::kWhite, SignKind::kR2_1);
  SignTracker young(SpeedConfirmConfig{});
  young.update(0, {obs(300, SignKind::kR2_1, limit)});
  young.update(1, {obs(305, SignKind::kR2_1)});
  EXPECT_TRUE(young.predictions(2, 5).empty()) << "two boxes are no motion estimate";
  young.update(2, {obs(310, SignKind::kR2_1)});
  EXPECT_EQ(young.predictions(3, 5).size(), 1U);

  SignTracker unread(SpeedConfirmConfig{});
  for (int f = 0; f < 5; ++f) unread.update(f, {obs(300, SignKind::kR2_1)});
  EXPECT_TRUE(unread.predictions(5, 5).empty()) << "nothing says it is a speed sign";

  SignTracker silent(SpeedConfirmConfig{});
  silent.update(0, {obs(300, SignKind::kR2_1, limit)});
  silent.update(1, {obs(300, SignKind::kR2_1, nothing)});
  silent.update(2, {obs(300, SignKind::kR2_1)});
  EXPECT_EQ(silent.predictions(3, 5).size(), 1U) << "one reading without the sign's text";
  silent.update(3, {obs(300, SignKind::kR2_1, nothing)});
  EXPECT_TRUE(silent.predictions(4, 5).empty()) << "two: it confirms nothing until it reads its sign again";

  SignTracker decided(two_readings());
  bool confirmed = false;
  for (int f = 0; f < 16; ++f) confirmed |= !decided.update(f, {obs(300, SignKind::kR2_1, limit)}).empty();
  ASSERT_TRUE(confirmed);
  EXPECT_TRUE(decided.predictions(17, 5).empty()) << "its value is known";
}

// A reading of the predicted box counts for its track without moving it or counting a frame.
TEST(SignTracker, AReadingForATrackNeitherMovesItNorCountsAFrame) {
  SignTracker tracker(two_readings());
  std::vector<int> ids;
  const SpeedText limit = text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kR2_1);
  for (int f = 0; f < 14; ++f) EXPECT_TRUE(tracker.update(f, {obs(300, SignKind::kR2_1)}, &ids).empty());
  const int id = ids.at(0);
  for (int f = 14; f < 20; ++f) {
    SignObservation predicted = obs(300, SignKind::kR2_1, limit);
    predicted.read_for_track = id;
    EXPECT_TRUE(tracker.update(f, {predicted}).empty()) << "14 frames seen, 15 needed: frame " << f;
  }
  EXPECT_EQ(tracker.last_seen(id)->frame, 13);
  // The detector's next box is its 15th frame: the readings of the predicted boxes confirm.
  const auto d = tracker.update(20, {obs(300, SignKind::kR2_1)});
  ASSERT_EQ(d.size(), 1U);
  EXPECT_EQ(d[0].value_mph, 45);
}

// A predicted box's reading counts the frame only when it saw the sign's text; the box never moves the track.
TEST(SignTracker, APredictedBoxCountsAFrameOnlyWhenItsReadingSawTheSign) {
  SpeedConfirmConfig rules = two_readings();
  rules.coast_frames = 0;  // the frames with a box only, which a predicted box is when it saw the sign
  SignTracker tracker(rules);
  std::vector<int> ids;
  for (int f = 0; f < 10; ++f) tracker.update(f, {obs(300, SignKind::kR2_1)}, &ids);
  const int id = ids.at(0);
  const auto predicted_box = [&](std::int64_t f, std::optional<SpeedText> reading) {
    SignObservation o = obs(310, SignKind::kR2_1, std::move(reading));
    o.read_for_track = id;
    o.predicted_in = f;
    return o;
  };
  for (int f = 10; f < 14; ++f) EXPECT_TRUE(tracker.update(f, {predicted_box(f, std::nullopt)}).empty());
  EXPECT_TRUE(
      tracker.update(14, {predicted_box(14, text("FINES DOUBLE", SignColour::kWhite, SignKind::kR2_1))})
          .empty());
  const SpeedText limit = text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kR2_1);
  for (int f = 15; f < 19; ++f)
    EXPECT_TRUE(tracker.update(f, {predicted_box(f, limit)}).empty()) << "frame " << f << " is not the 15th";
  const auto d = tracker.update(19, {predicted_box(19, limit)});
  ASSERT_EQ(d.size(), 1U) << "10 boxes and 5 predicted boxes that read the sign";
  EXPECT_EQ(d[0].value_mph, 45);
  EXPECT_EQ(tracker.last_seen(id)->frame, 9);
  EXPECT_EQ(tracker.last_seen(id)->box.x, 300.0F);
}

// Live, the reading of a predicted box arrives frames later: it counts the frame it was taken in, once.
TEST(SignTracker, ALateReadingOfAPredictedBoxCountsItsOwnFrameOnce) {
  SignTracker tracker(two_readings());
  std::vector<int> ids;
  const SpeedText limit = text("SPEED LIMIT 45", SignColour::kWhite, SignKind::kR2_1);
  for (int f = 0; f < 14; ++f)
    EXPECT_TRUE(tracker.update(f, {obs(300, SignKind::kR2_1, limit)}, &ids).empty());
  const int id = ids.at(0);
  const auto late = [&](std::int64_t predicted_in) {
    SignObservation o = obs(300, SignKind::kR2_1, limit);
    o.read_for_track = id;
    o.predicted_in = predicted_in;
    return o;
  };
  EXPECT_TRUE(tracker.update(18, {late(13)}).empty()) << "frame 13 was counted by its box";
  const auto d = tracker.update(20, {late(16)});
  ASSERT_EQ(d.size(), 1U) << "frame 16 is the 15th";
  EXPECT_EQ(d[0].value_mph, 45);
}

// A track started by text of unknown type (the full-frame pass found the board's text) that then is seen as
// a board votes like one.
TEST(SignTracker, SignOfUnknownTypeSeenAsABoardIsABoard) {
  SignTracker tracker(SpeedConfirmConfig{});
  tracker.update(0, {obs(300, SignKind::kStaticSign)});
  std::vector<SignDecision> all;
  const char* phases[] = {"25 MPH", "25 MPH", "SPEED LIMIT", "25 MPH"};
  for (int f = 1; f <= 4; ++f) {
    auto d = tracker.update(f, {obs(300, SignKind::kMessageBoard,
                                    text(phases[f - 1], SignColour::kDark, SignKind::kMessageBoard), 0.8F)});
    all.insert(all.end(), d.begin(), d.end());
  }
  ASSERT_EQ(all.size(), 1U);
  EXPECT_EQ(all[0].value_mph, 25);
  EXPECT_EQ(all[0].cls, ReadingClass::kRegulatory);
  EXPECT_EQ(all[0].source, LimitSource::kMessageBoard);
}

// A night R2-1 too small to read can be proposed as a dark LED panel, and its track then votes as a board;
// once it is seen as a printed sign in most of its boxes of 30 px or more, its limit is reported as a
// static sign's. A board seen as a board stays one (the two tests above).
TEST(SignTracker, BoardTrackSeenAsAPrintedSignReportsAStaticSign) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<SignDecision> all;
  for (int f = 0; f < 8; ++f) {
    const bool small = f < 3;
    std::optional<SpeedText> r;
    if (!small) r = text("SPEED LIMIT 60", SignColour::kWhite, SignKind::kStaticSign);
    const float h = small ? 20.0F : 40.0F;
    auto d = tracker.update(f, {{cv::Rect2f(300, 100, 0.8F * h, h),
                                 small ? SignKind::kMessageBoard : SignKind::kStaticSign, r, 0.9F}});
    all.insert(all.end(), d.begin(), d.end());
  }
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all[0].value_mph, 60);
  EXPECT_EQ(all[0].cls, ReadingClass::kRegulatory);
  EXPECT_EQ(all[0].source, LimitSource::kStaticSign) << all[0].reason;
  EXPECT_NE(all[0].reason.find("message-board vote"), std::string::npos) << all[0].reason;
}

TEST(SignTracker, BoardWithAdvisoryPhaseIsNotALimit) {
  SignTracker tracker(SpeedConfirmConfig{});
  std::vector<SignDecision> all;
  for (int f = 0; f < 8; ++f) {
    auto d = tracker.update(
        f, {obs(300, SignKind::kMessageBoard,
                text(f % 2 ? "REDUCE SPEED" : "35 MPH", SignColour::kDark, SignKind::kMessageBoard))});
    all.insert(all.end(), d.begin(), d.end());
  }
  for (const auto& d : all) EXPECT_NE(d.cls, ReadingClass::kRegulatory);
}

TEST(SpeedLimitTracker, HoldsUntilNextLimitOrZoneEnd) {
  SpeedLimitTracker s;
  auto e =
      s.update(10, {{1, ReadingClass::kPending, 45, "", LimitSource::kStaticSign, 1.0, 10, "ahead", {}, 10}},
               ZoneState::kApproaching);
  EXPECT_EQ(s.state().pending_limit_mph, 45);
  e = s.update(20,
               {{2, ReadingClass::kRegulatory, 45, "", LimitSource::kStaticSign, 0.9, 20, "r2-1", {}, 20}},
               ZoneState::kInside);
  EXPECT_EQ(s.state().speed_limit_mph, 45);
  EXPECT_FALSE(s.state().pending_limit_mph);
  EXPECT_EQ(e.size(), 2U);
  EXPECT_EQ(s.state().frame_confirmed, 20);
  for (int f = 21; f < 100; ++f) EXPECT_TRUE(s.update(f, {}, ZoneState::kInside).empty());
  EXPECT_EQ(s.state().speed_limit_mph, 45);
  s.update(100, {{3, ReadingClass::kAdvisory, 35, "", LimitSource::kStaticSign, 1.0, 100, "plaque", {}, 100}},
           ZoneState::kInside);
  EXPECT_EQ(s.state().speed_limit_mph, 45) << "an advisory plaque never changes the legal limit";
  EXPECT_EQ(s.state().advisory_mph, 35);
  EXPECT_TRUE(s.update(110, {}, ZoneState::kExiting).empty());
  EXPECT_EQ(s.state().speed_limit_mph, 45);
  e = s.update(120, {}, ZoneState::kOutside);
  EXPECT_FALSE(s.state().speed_limit_mph);
  ASSERT_FALSE(e.empty());
  EXPECT_NE(e[0].reason.find("zone ended"), std::string::npos);
}

// Property: over random decision/zone sequences the limit changes only with an event, only to a plausible
// value from a regulatory decision, and is empty after every return to OUTSIDE.
TEST(SpeedLimitTracker, PropertyRandomSequences) {
  std::mt19937 rng(7);
  for (int run = 0; run < 200; ++run) {
    SpeedLimitTracker s;
    std::optional<int> last;
    ZoneState prev_zone = ZoneState::kOutside;
    for (int f = 0; f < 300; ++f) {
      std::vector<SignDecision> ds;
      if (rng() % 10 == 0) {
        SignDecision d;
        d.cls = static_cast<ReadingClass>(rng() % 7);
        d.value_mph = static_cast<int>(rng() % 100);
        d.frame = f;
        ds.push_back(d);
      }
      const auto zone = static_cast<ZoneState>(rng() % 20 == 0 ? rng() % 4 : (f / 50) % 4);
      const auto events = s.update(f, ds, zone);
      const auto& now = s.state().speed_limit_mph;
      if (now != last) {
        bool evented = false;
        for (const auto& e : events) evented |= e.field == "speed_limit_mph" && e.to == now;
        EXPECT_TRUE(evented);
      }
      if (now) {
        EXPECT_TRUE(plausible_limit(*now));
        if (now != last) {
          ASSERT_FALSE(ds.empty());
          EXPECT_EQ(ds[0].cls, ReadingClass::kRegulatory);
        }
      }
      if (zone == ZoneState::kOutside && prev_zone != ZoneState::kOutside) {
        EXPECT_FALSE(now);
      }
      last = now;
      prev_zone = zone;
    }
  }
}

}  // namespace
}  // namespace workzone
