#pragma once
// Law-aware reading of sign text (MUTCD; field-notes D4). Only an explicit regulatory sign or phrase yields
// a legal limit: a white R2-1 (SPEED LIMIT NN, or its bare numeral when the crop is known to be an R2-1),
// an optional WORK ZONE plaque, a digital speed-limit sign, or a message-board SPEED LIMIT phase. Yellow and
// orange static signs are warnings, so their numbers are advisory (W13-1P) or pending (W3-5).
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace workzone {

enum class SignColour { kUnknown, kWhite, kYellow, kOrange, kDark };
enum class SignKind {
  kUnknown,       // e.g. a line found by full-frame text detection
  kStaticSign,    // a detector-proposed sign crop of unknown type
  kR2_1,          // a crop known to be a white rectangular regulatory sign (a bare numeral is its limit)
  kDigitalSign,   // LED speed-limit sign
  kMessageBoard,  // PCMS; phases are fused over time
};
inline constexpr std::size_t kSignKinds = 5;
static_assert(static_cast<std::size_t>(SignKind::kMessageBoard) + 1 == kSignKinds);

/// Lit LED dots on a dark panel: flicker and banding apply, and the line readers for LED text.
constexpr bool is_led(SignKind kind) {
  return kind == SignKind::kDigitalSign || kind == SignKind::kMessageBoard;
}

enum class ReadingClass { kNone, kRegulatory, kPending, kConditional, kAdvisory, kZoneCue, kValueOnly };
enum class ZoneCue { kNone, kRoadWorkAhead, kEndRoadWork, kLaneClosed, kFlaggerAhead, kWorkZone };

struct TextContext {
  SignColour colour = SignColour::kUnknown;
  SignKind kind = SignKind::kUnknown;
  // Set by callers for text found in the frame's corner bands on a non-sign background (a dash-cam's
  // burned-in clock/GPS speed): it is never a limit, whatever it says.
  bool overlay = false;
};

struct SpeedText {
  ReadingClass cls = ReadingClass::kNone;
  std::optional<int> value_mph;
  ZoneCue cue = ZoneCue::kNone;
  std::string condition;             // "workers_present" or "when_flashing" for kConditional
  bool limit_phrase = false;         // SPEED LIMIT (or LIMIT) was read, with or without a value
  bool advisory_phrase = false;      // SLOW, REDUCE SPEED, ...
  bool work_zone = false;            // WORK ZONE plaque text
  bool fines = false;                // FINES DOUBLE / HIGHER
  bool overlay = false;              // read as a camera overlay (TextContext::overlay): never a sign
  std::vector<int> rejected_values;  // numbers in a speed slot that are not 5..85 in steps of 5
  // The bytes of the parsed text value_mph was read from (confusable letters trimmed off its ends
  // excluded), and the lowest recognition confidence among their characters, which the sign reader sets
  // (the parser sees no confidences; 0 until set). A reading's mean confidence hides an unsure digit.
  std::size_t value_begin = 0;
  std::size_t value_end = 0;
  float value_confidence = 0.0F;
  std::string normalized;  // upper-case tokens after contextual confusion repair
  std::string reason;      // why this class (one phrase, for events and debugging)
};

/// Classifies one reading (all text lines of one sign, joined with spaces, in reading order).
SpeedText parse_speed_text(std::string_view text, const TextContext& context);

/// 5..85 mph in steps of 5: the values US signs post.
bool plausible_limit(int mph);

/// `read` is `value` with its leading digit(s) lost ("5" for 65: flickered off, banded, cut, or too small to
/// read), which readings of one sign take as that value rather than as a second one.
bool lost_leading_digits(int read, int value);

const char* to_string(ReadingClass cls);
const char* to_string(ZoneCue cue);
const char* to_string(SignColour colour);
const char* to_string(SignKind kind);

}  // namespace workzone
