#include <gtest/gtest.h>

#include "workzone/speed/speed_text.hpp"

namespace workzone {
namespace {

struct Golden {
  const char* text;
  SignColour colour;
  SignKind kind;
  ReadingClass cls;
  int value;  // 0 = no value
};

// Names each case by its text, so ctest's test names are stable (the default printer shows pointer bytes).
void PrintTo(const Golden& g, std::ostream* os) { *os << '"' << g.text << '"'; }

constexpr auto W = SignColour::kWhite;
constexpr auto Y = SignColour::kYellow;
constexpr auto O = SignColour::kOrange;
constexpr auto U = SignColour::kUnknown;
constexpr auto D = SignColour::kDark;
constexpr auto R21 = SignKind::kR2_1;
constexpr auto ST = SignKind::kStaticSign;
constexpr auto MB = SignKind::kMessageBoard;
constexpr auto DG = SignKind::kDigitalSign;
constexpr auto UK = SignKind::kUnknown;

class GoldenTest : public ::testing::TestWithParam<Golden> {};

TEST_P(GoldenTest, Classifies) {
  const Golden& g = GetParam();
  const SpeedText r = parse_speed_text(g.text, {g.colour, g.kind, false});
  EXPECT_EQ(to_string(r.cls), std::string(to_string(g.cls)))
      << g.text << " -> " << r.normalized << " (" << r.reason << ")";
  if (g.value == 0) {
    EXPECT_FALSE(r.value_mph.has_value()) << g.text << " -> " << *r.value_mph;
  } else {
    ASSERT_TRUE(r.value_mph.has_value()) << g.text << " -> " << r.normalized;
    EXPECT_EQ(*r.value_mph, g.value) << g.text;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Strings, GoldenTest,
    ::testing::Values(
        // Regulatory R2-1 and its OCR damage.
        Golden{"SPEED LIMIT 45", W, ST, ReadingClass::kRegulatory, 45},
        Golden{"SPEEDLIMIT45", U, UK, ReadingClass::kRegulatory, 45},
        Golden{"SPEED LIMIT45", W, ST, ReadingClass::kRegulatory, 45},
        Golden{"speed limit 45", W, ST, ReadingClass::kRegulatory, 45},
        Golden{"SPEED 11M1T 45", W, ST, ReadingClass::kRegulatory, 45},  // the reference's own normalisation
        Golden{"SPEED L1MIT 4S", W, ST, ReadingClass::kRegulatory, 45},
        Golden{"5PEED LIMIT 55", W, ST, ReadingClass::kRegulatory, 55},
        Golden{"SPEED LIMIT SS", W, ST, ReadingClass::kRegulatory, 55},  // letters in the number slot
        Golden{"SPEED LIMIT 3O", W, ST, ReadingClass::kRegulatory, 30},
        Golden{"SPEED LIMIT 2O", W, ST, ReadingClass::kRegulatory, 20},
        Golden{"SPEED LIMIT 6S", W, ST, ReadingClass::kRegulatory, 65},
        Golden{"SPEED LIMIT B5", W, ST, ReadingClass::kRegulatory, 85},
        Golden{"SPEED LIMIT Z5", W, ST, ReadingClass::kRegulatory, 25},
        Golden{"SPEEO LIMIT 40", W, ST, ReadingClass::kRegulatory, 40},
        Golden{"SPED LIMIT 40", W, ST, ReadingClass::kRegulatory, 40},  // one letter dropped
        Golden{"SPEEDLIMT 35", W, ST, ReadingClass::kRegulatory, 35},
        Golden{"SPEED LIMIT 45 MPH", W, ST, ReadingClass::kRegulatory, 45},
        Golden{"LIMIT 30", W, ST, ReadingClass::kRegulatory, 30},         // the reference returned None
        Golden{"SPEED LIMIT 451", W, ST, ReadingClass::kNone, 0},         // 451 is real digits: rejected
        Golden{"SPEED LIMIT 45I", W, ST, ReadingClass::kRegulatory, 45},  // border stroke read as I
        Golden{"SPEED LIMIT 5.5", W, ST, ReadingClass::kRegulatory, 55},  // worn paint read as a dot
        Golden{"WORK ZONE SPEED LIMIT 45", W, ST, ReadingClass::kRegulatory, 45},
        Golden{"WORKZONE SPEEDLIMIT 55 FINES DOUBLE", W, ST, ReadingClass::kRegulatory, 55},
        Golden{"45", W, R21, ReadingClass::kRegulatory, 45},  // bare numeral on an R2-1 crop
        Golden{"4S", W, R21, ReadingClass::kRegulatory, 45},
        Golden{"SPEED 45", W, R21, ReadingClass::kRegulatory, 45},
        Golden{"45", U, UK, ReadingClass::kValueOnly, 45},  // a bare number anywhere else
        // Implausible values are rejected.
        Golden{"SPEED LIMIT 47", W, ST, ReadingClass::kNone, 0},
        Golden{"SPEED LIMIT 90", W, ST, ReadingClass::kNone, 0},
        Golden{"SPEED LIMIT 0", W, ST, ReadingClass::kNone, 0},
        Golden{"SPEED LIMIT 5", W, ST, ReadingClass::kRegulatory, 5},
        Golden{"SPEED LIMIT 85", W, ST, ReadingClass::kRegulatory, 85},
        // Message boards (phases) and digital signs.
        Golden{"SPEED LIMIT / 45 MPH", D, MB, ReadingClass::kRegulatory, 45},
        Golden{"SPEED LIMIT", D, MB, ReadingClass::kNone, 0},
        Golden{"45 MPH", D, MB, ReadingClass::kValueOnly, 45},
        Golden{"45MPH", D, MB, ReadingClass::kValueOnly, 45},
        Golden{"45 6PH", D, MB, ReadingClass::kValueOnly, 45},           // M read as 6
        Golden{"SPEED LIMIT 45", O, MB, ReadingClass::kRegulatory, 45},  // amber LEDs are not a warning sign
        Golden{"SPEED LIMIT 40", D, DG, ReadingClass::kRegulatory, 40},
        Golden{"YOUR SPEED 45", D, DG, ReadingClass::kNone, 0},
        // A digital sign's small legend, read line by line above its panel: L or I of LIMIT read as U.
        Golden{"SPEED UMIT 30", W, DG, ReadingClass::kRegulatory, 30},
        Golden{"sEro UMIT 30", W, DG, ReadingClass::kRegulatory, 30},
        Golden{"LUMIT 45", W, DG, ReadingClass::kRegulatory, 45},
        Golden{"MINIMUM 45", W, DG, ReadingClass::kNone, 0},
        // A glared R2-1's small legend: LIMIT's thin last letters lost, or read as one glyph.
        Golden{"PEEO LIMT 60", W, ST, ReadingClass::kRegulatory, 60},
        Golden{"SPEED LIME 55 TNC", W, ST, ReadingClass::kRegulatory, 55},
        Golden{"SPEED LIM 35", W, ST, ReadingClass::kRegulatory, 35},
        Golden{"SPEED LIMI 40", U, UK, ReadingClass::kRegulatory, 40},
        Golden{"SPEEDLIM45", U, UK, ReadingClass::kRegulatory, 45},
        Golden{"LIME 55", U, UK, ReadingClass::kValueOnly, 55},  // no SPEED: a word, not the legend
        Golden{"SPEED LIMESTONE 45", U, UK, ReadingClass::kValueOnly, 45},  // a longer word is not LIMIT
        Golden{"SPEED LIME 45 AHEAD", W, ST, ReadingClass::kPending, 45},
        // Pending (W3-5).
        Golden{"SPEED LIMIT 45 AHEAD", Y, ST, ReadingClass::kPending, 45},
        Golden{"SPEED LIMIT 45 AHEAD", W, ST, ReadingClass::kPending, 45},
        Golden{"SPEEDLIMIT45AHEAD", U, UK, ReadingClass::kPending, 45},
        Golden{"REDUCED SPEED AHEAD", Y, ST, ReadingClass::kPending, 0},
        Golden{"REDUCED SPEED LIMIT AHEAD", Y, ST, ReadingClass::kPending, 0},
        Golden{"SPEED LIMIT 45", Y, ST, ReadingClass::kPending, 45},  // yellow: a W3-5 whose AHEAD was lost
        // Conditional.
        Golden{"SPEED LIMIT 45 WHEN WORKERS PRESENT", W, ST, ReadingClass::kConditional, 45},
        Golden{"WORK ZONE SPEED LIMIT 55 WHEN WORKERS ARE PRESENT", W, ST, ReadingClass::kConditional, 55},
        Golden{"SCHOOL SPEED LIMIT 20 WHEN FLASHING", W, ST, ReadingClass::kConditional, 20},
        Golden{"SPEEDLIMIT25WHENFLASHING", W, ST, ReadingClass::kConditional, 25},
        // Advisory.
        Golden{"45 MPH", Y, ST, ReadingClass::kAdvisory, 45},
        Golden{"45 MPH", O, ST, ReadingClass::kAdvisory, 45},
        Golden{"4S MPH", Y, ST, ReadingClass::kAdvisory, 45},
        Golden{"SLOW", O, ST, ReadingClass::kAdvisory, 0},
        Golden{"REDUCE SPEED", D, MB, ReadingClass::kAdvisory, 0},
        Golden{"REDUCE SPEED 25 MPH", D, MB, ReadingClass::kAdvisory, 25},
        Golden{"SLOW 35 MPH", D, MB, ReadingClass::kAdvisory, 35},
        // Zone cues.
        Golden{"ROAD WORK AHEAD", O, ST, ReadingClass::kZoneCue, 0},
        Golden{"R0AD W0RK AHEAD", O, ST, ReadingClass::kZoneCue, 0},
        Golden{"ROADWORKAHEAD", O, ST, ReadingClass::kZoneCue, 0},
        Golden{"ROAD WORK 500 FT", O, ST, ReadingClass::kZoneCue, 0},
        Golden{"ROAD WORK NEXT 5 MILES", O, ST, ReadingClass::kZoneCue, 0},
        Golden{"END ROAD WORK", O, ST, ReadingClass::kZoneCue, 0},
        Golden{"RIGHT LANE CLOSED AHEAD", O, ST, ReadingClass::kZoneCue, 0},
        Golden{"FLAGGER AHEAD", O, ST, ReadingClass::kZoneCue, 0},
        // None.
        Golden{"LIBERTY BRIDGE", U, UK, ReadingClass::kNone, 0},
        Golden{"TONIGHT 9PM-5AM", D, MB, ReadingClass::kNone, 0},
        Golden{"EXIT 48", U, UK, ReadingClass::kNone, 0},
        Golden{"22 MPH", U, UK, ReadingClass::kNone, 0},  // a dash-cam overlay: implausible anyway
        Golden{"MINIMUM SPEED 40", W, ST, ReadingClass::kNone, 0},
        Golden{"TRUCKS 45", W, ST, ReadingClass::kNone, 0},
        Golden{"SPEED LIMIT 100 KMH", W, ST, ReadingClass::kNone, 0},
        Golden{"", U, UK, ReadingClass::kNone, 0}));

TEST(SpeedText, ZoneCueKinds) {
  EXPECT_EQ(parse_speed_text("ROAD WORK AHEAD", {}).cue, ZoneCue::kRoadWorkAhead);
  EXPECT_EQ(parse_speed_text("END ROAD WORK", {}).cue, ZoneCue::kEndRoadWork);
  EXPECT_EQ(parse_speed_text("ENDROADWORK", {}).cue, ZoneCue::kEndRoadWork);
  EXPECT_EQ(parse_speed_text("LEFT LANE CLOSED", {}).cue, ZoneCue::kLaneClosed);
  EXPECT_EQ(parse_speed_text("FLAGGER AHEAD", {}).cue, ZoneCue::kFlaggerAhead);
  // A cue on the same board as a limit keeps both.
  const auto r =
      parse_speed_text("WORK ZONE SPEED LIMIT 45", {SignColour::kWhite, SignKind::kStaticSign, false});
  EXPECT_EQ(r.cue, ZoneCue::kWorkZone);
  EXPECT_TRUE(r.work_zone);
}

TEST(SpeedText, ConditionNames) {
  EXPECT_EQ(parse_speed_text("SPEED LIMIT 45 WHEN WORKERS PRESENT", {}).condition, "workers_present");
  EXPECT_EQ(parse_speed_text("SPEED LIMIT 45 WHEN FLASHING", {}).condition, "when_flashing");
}

TEST(SpeedText, OverlayIsNeverALimit) {
  for (const char* text : {"25 MPH", "SPEED LIMIT 45", "45", "GPS 35MPH 2024/05/01 12:00"}) {
    const auto r = parse_speed_text(text, {SignColour::kWhite, SignKind::kR2_1, true});
    EXPECT_EQ(r.cls, ReadingClass::kNone) << text;
  }
  // Even without the overlay flag, a number + MPH outside a sign crop is not regulatory.
  EXPECT_NE(parse_speed_text("25 MPH", {}).cls, ReadingClass::kRegulatory);
}

TEST(SpeedText, RejectedValuesAreReported) {
  const auto r = parse_speed_text("SPEED LIMIT 47", {});
  ASSERT_EQ(r.rejected_values.size(), 1U);
  EXPECT_EQ(r.rejected_values[0], 47);
}

TEST(SpeedText, NormalizedText) {
  EXPECT_EQ(parse_speed_text("SPEED 11M1T 4S", {}).normalized, "SPEED LIMIT 45");
  EXPECT_EQ(parse_speed_text("WORKZONESPEEDLIMIT55", {}).normalized, "WORK ZONE SPEED LIMIT 55");
}

// Where in the text the value was read, so its characters' confidences can be told from the rest.
TEST(SpeedText, ValueBytesNameTheCharactersOfTheValue) {
  const auto span = [](std::string_view text, const TextContext& context = {}) {
    const SpeedText r = parse_speed_text(text, context);
    return r.value_mph ? std::string(text.substr(r.value_begin, r.value_end - r.value_begin)) : "-";
  };
  EXPECT_EQ(span("SPEED LIMIT S0"), "S0");
  EXPECT_EQ(span("SPEED LIMIT 45I"), "45") << "a border stroke trimmed off is not the value";
  EXPECT_EQ(span("I45 MPH"), "45");
  EXPECT_EQ(span("\u5143 45", {SignColour::kWhite, SignKind::kR2_1, false}), "45") << "after a 3-byte glyph";
  EXPECT_EQ(span("SPEED LIMIT 5.5"), "5.5") << "a dot inside a value is texture";
  EXPECT_EQ(span("WORKZONESPEEDLIMIT55"), "55");
  EXPECT_EQ(span("ROAD WORK AHEAD"), "-");
}

TEST(SpeedText, PlausibleLimits) {
  int count = 0;
  for (int v = -10; v <= 200; ++v) count += plausible_limit(v) ? 1 : 0;
  EXPECT_EQ(count, 17);
  EXPECT_FALSE(plausible_limit(90));
}

TEST(SpeedText, LostLeadingDigits) {
  EXPECT_TRUE(lost_leading_digits(5, 65));
  EXPECT_TRUE(lost_leading_digits(5, 75));
  EXPECT_FALSE(lost_leading_digits(5, 50));  // 50 ends in 0
  EXPECT_FALSE(lost_leading_digits(65, 5));  // the longer value is not a part of the shorter
  EXPECT_FALSE(lost_leading_digits(55, 55));
  EXPECT_FALSE(lost_leading_digits(15, 45));
}

}  // namespace
}  // namespace workzone
