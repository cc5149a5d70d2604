#include "workzone/speed/speed_text.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <tuple>
#include <utility>

#include <spdlog/spdlog.h>

namespace workzone {
namespace {

// Characters the recogniser confuses collapse to one class, so keywords match whichever glyph was read
// (LIMIT read as L1MIT or 11M1T still matches; the reference's bug was repairing digits before matching).
char canon(char c) {
  switch (c) {
    case '0':
    case 'O':
    case 'D':
    case 'Q':
      return 'O';
    case '1':
    case 'I':
    case 'L':
      return 'I';
    case '5':
    case 'S':
      return 'S';
    case '8':
    case 'B':
      return 'B';
    case '2':
    case 'Z':
      return 'Z';
    case '6':
    case 'G':
      return 'G';
    default:
      return c;
  }
}

// The digit a letter most likely stands for, in a slot where a number is expected.
char as_digit(char c) {
  if (c >= '0' && c <= '9') return c;
  switch (c) {
    case 'O':
    case 'D':
    case 'Q':
      return '0';
    case 'I':
    case 'L':
    case 'J':
      return '1';
    case 'S':
      return '5';
    case 'B':
      return '8';
    case 'Z':
      return '2';
    case 'G':
      return '6';
    case 'T':
      return '7';
    default:
      return 0;
  }
}

enum Kw {
  kSpeedLimit,
  kReducedSpeed,
  kReduceSpeed,
  kSpeed,
  kLimit,
  kMph,
  kKmh,
  kAhead,
  kWorkZone,
  kRoadWork,
  kEnd,
  kWorkersPresent,
  kWhenFlashing,
  kSlow,
  kLaneClosed,
  kLane,
  kClosed,
  kFlagger,
  kFines,
  kMinimum,
  kMaximum,
  kDistance,
  kNext,
  kTrucks,
  kNight,
  kYourSpeed,
  kCount
};

struct Keyword {
  const char* text;
  Kw id;
  // > 0: the phrase may also be read truncated, its first `truncate_keep` letters a whole word with at most
  // one letter more (Scanner::find_truncated).
  std::size_t truncate_keep = 0;
};

// Longest first: a longer phrase claims its characters before its parts can.
constexpr std::array kKeywords{
    Keyword{"WHENWORKERSPRESENT", kWorkersPresent},
    Keyword{"WHENWORKERSAREPRESENT", kWorkersPresent},
    Keyword{"REDUCEDSPEEDLIMIT", kReducedSpeed},
    Keyword{"WORKERSPRESENT", kWorkersPresent},
    Keyword{"REDUCEDSPEED", kReducedSpeed},
    Keyword{"WHENFLASHING", kWhenFlashing},
    Keyword{"REDUCESPEED", kReduceSpeed},
    Keyword{"LANESCLOSED", kLaneClosed},
    Keyword{"SPEEDLIMIT", kSpeedLimit, 8},  // SPEED LIM: a small legend's thin last letters lost
    Keyword{"SPEEDUMIT", kSpeedLimit},      // the L of a small LIMIT legend read as U, its I lost
    Keyword{"LANECLOSED", kLaneClosed},
    Keyword{"WHENWORKERS", kWorkersPresent},
    Keyword{"YOURSPEED", kYourSpeed},
    Keyword{"ROADWORK", kRoadWork},
    Keyword{"WORKZONE", kWorkZone},
    Keyword{"FLASHING", kWhenFlashing},
    Keyword{"FLAGGER", kFlagger},
    Keyword{"MINIMUM", kMinimum},
    Keyword{"MAXIMUM", kMaximum},
    Keyword{"CLOSED", kClosed},
    Keyword{"TRUCKS", kTrucks},
    Keyword{"DOUBLE", kFines},
    Keyword{"HIGHER", kFines},
    Keyword{"FINES", kFines},
    Keyword{"SPEED", kSpeed},
    Keyword{"LIMIT", kLimit},
    Keyword{"LUMIT", kLimit},  // the I of a small LIMIT legend read as U
    Keyword{"UMIT", kLimit},   // its L read as U (and its I lost): no other word looks like either
    Keyword{"LMIT", kLimit},   // its I lost (a dot-pitch blur of the legend of a digital sign 40-50 px tall)
    Keyword{"LIMT", kLimit},   // its other I lost (a glared R2-1's legend: glare drive 815's "PEEO LIMT 60")
    Keyword{"AHEAD", kAhead},
    Keyword{"MILES", kDistance},
    Keyword{"NIGHT", kNight},
    Keyword{"MILE", kDistance},
    Keyword{"FEET", kDistance},
    Keyword{"SLOW", kSlow},
    Keyword{"LANE", kLane},
    Keyword{"NEXT", kNext},
    Keyword{"MPH", kMph},
    Keyword{"GPH", kMph},
    Keyword{"NPH", kMph},
    Keyword{"KMH", kKmh},
    Keyword{"KPH", kKmh},
    Keyword{"END", kEnd},
    Keyword{"FT", kDistance},
};

int edit_distance(std::string_view a, std::string_view b) {
  std::vector<int> prev(b.size() + 1);
  std::vector<int> cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

struct Span {
  std::size_t begin = 0;
  std::size_t end = 0;  // exclusive
  Kw kw = kCount;       // kCount marks a number
  int value = 0;
  // A number's characters that make its value (confusable letters trimmed off its ends excluded).
  std::size_t value_begin = 0;
  std::size_t value_end = 0;
};

class Scanner {
 public:
  explicit Scanner(std::string_view text) {
    bool gap = true;
    for (std::size_t at = 0; at < text.size(); ++at) {
      const char raw = text[at];
      const auto u = static_cast<unsigned char>(raw);
      if (u < 128 && std::isalnum(u)) {
        const char c = static_cast<char>(std::toupper(u));
        source_.push_back(at);
        boundary_.push_back(gap);
        compact_ += c;
        canon_ += canon(c);
        gap = false;
      } else if (raw != '.' && raw != ',' && raw != '\'') {
        // A dot or comma between glyphs is usually sign texture ("5.5" for a worn 55), not a word break.
        gap = true;
      }
    }
    boundary_.push_back(true);
    owner_.assign(compact_.size(), -1);
  }

  void match_keywords() {
    // Exact long phrases, then misspelt long phrases, then short words: a damaged SPEEDLIMT must be claimed
    // whole before SPEED takes its first five letters.
    for (int pass = 0; pass < 3; ++pass) {
      for (const auto& kw : kKeywords) {
        const std::string key = canonical(kw.text);
        const std::size_t m = key.size();
        if ((pass < 2) != (m >= 6)) continue;
        const std::size_t slack = pass == 1 ? (m >= 11 ? 2 : 1) : 0;
        while (find(key, kw.id, slack)) {
        }
        if (pass == 1 && kw.truncate_keep > 0)
          while (find_truncated(key, kw.truncate_keep, kw.id)) {
          }
      }
    }
  }

  void match_numbers() {
    std::size_t i = 0;
    while (i < compact_.size()) {
      if (owner_[i] >= 0) {
        ++i;
        continue;
      }
      std::size_t j = i + 1;
      while (j < compact_.size() && owner_[j] < 0 && !boundary_[j]) ++j;
      try_number(i, j);
      i = j;
    }
    std::sort(spans_.begin(), spans_.end(), [](const Span& a, const Span& b) { return a.begin < b.begin; });
  }

  const std::vector<Span>& spans() const { return spans_; }
  // The bytes of the scanned text a number's value was read from.
  std::pair<std::size_t, std::size_t> value_bytes(const Span& number) const {
    return {source_[number.value_begin], source_[number.value_end - 1] + 1};
  }
  bool has(Kw kw) const {
    return std::any_of(spans_.begin(), spans_.end(), [kw](const Span& s) { return s.kw == kw; });
  }

 private:
  static std::string canonical(std::string_view s) {
    std::string out;
    for (char c : s) out += canon(c);
    return out;
  }

  bool free_range(std::size_t b, std::size_t e) const {
    for (std::size_t k = b; k < e; ++k)
      if (owner_[k] >= 0) return false;
    return true;
  }
  bool is_digit(std::size_t k) const { return std::isdigit(static_cast<unsigned char>(compact_[k])) != 0; }
  // A short keyword is only believed at a word edge, or where a space was dropped next to a number or
  // another keyword ("45MPH", "ENDROADWORK"); inside a longer word it is a coincidence.
  bool edge(std::size_t k, bool left) const {
    if (boundary_[k]) return true;
    const std::size_t n = left ? k - 1 : k;
    return owner_[n] >= 0 || is_digit(n);
  }

  bool find(const std::string& key, Kw id, std::size_t slack) {
    const std::size_t m = key.size();
    const std::size_t n = canon_.size();
    int best = -1;
    std::size_t best_b = 0;
    std::size_t best_e = 0;
    for (std::size_t b = 0; b < n; ++b) {
      for (std::size_t len = m > slack ? m - slack : 1; len <= m + slack && b + len <= n; ++len) {
        const std::size_t e = b + len;
        if (!free_range(b, e)) continue;
        const std::string_view sub(canon_.data() + b, len);
        int d = 0;
        if (slack == 0) {
          if (sub != key) continue;
        } else {
          if (sub.front() != key.front() || sub.back() != key.back()) continue;
          bool digits = false;
          for (std::size_t k = b; k < e; ++k) digits |= is_digit(k) && canon(compact_[k]) == compact_[k];
          if (digits) continue;
          d = edit_distance(sub, key);
          if (d > static_cast<int>(slack)) continue;
        }
        if (m <= 4 && (!edge(b, true) || !edge(e, false))) continue;
        if (best < 0 || d < best) {
          best = d;
          best_b = b;
          best_e = e;
        }
      }
    }
    if (best < 0) return false;
    claim(best_b, best_e, id);
    return true;
  }

  // A small legend's LIMIT loses its thin last letters, or reads them as one glyph: glared R2-1s 60-120 px
  // tall read "SPEED LIME 55" (unseen glare drive 811) and "SPEED LIM 35" (815), which the misspelling pass
  // cannot take (its match must end on the keyword's last letter). The phrase's first `keep` letters are
  // believed from the start of a word to its end, with at most one letter more; no other legend begins so.
  bool find_truncated(const std::string& key, std::size_t keep, Kw id) {
    const std::string_view prefix(key.data(), keep);
    const std::size_t n = canon_.size();
    for (std::size_t b = 0; b + keep <= n; ++b) {
      if (!boundary_[b] || std::string_view(canon_).substr(b, keep) != prefix) continue;
      for (std::size_t e = b + keep; e <= std::min(n, b + keep + 1); ++e) {
        if (e > b + keep && is_digit(e - 1)) break;  // the value, glued on
        if (!free_range(b, e)) break;
        if (boundary_[e] || is_digit(e)) {
          claim(b, e, id);
          return true;
        }
      }
    }
    return false;
  }

  void claim(std::size_t b, std::size_t e, Kw id) {
    const auto index = static_cast<int>(spans_.size());
    spans_.push_back({b, e, id, 0});
    for (std::size_t k = b; k < e; ++k) owner_[k] = index;
  }

  Kw neighbour(std::size_t b, std::size_t e, bool before) const {
    if (before && b > 0 && owner_[b - 1] >= 0) return spans_[static_cast<std::size_t>(owner_[b - 1])].kw;
    if (!before && e < owner_.size() && owner_[e] >= 0) return spans_[static_cast<std::size_t>(owner_[e])].kw;
    return kCount;
  }

  void try_number(std::size_t b, std::size_t e) {
    const Kw prev = neighbour(b, e, true);
    const Kw next = neighbour(b, e, false);
    const bool slot = prev == kLimit || prev == kSpeedLimit || next == kMph;
    bool real_digit = false;
    for (std::size_t k = b; k < e; ++k) real_digit |= is_digit(k);
    if (!real_digit && !slot) return;
    // Trim confusable letters at the ends that are not needed: "45I" (a border stroke read as I) is 45.
    std::string digits;
    std::vector<bool> converted;
    for (std::size_t k = b; k < e; ++k) {
      const char d = as_digit(compact_[k]);
      if (d == 0) return;
      digits += d;
      converted.push_back(!is_digit(k));
    }
    auto value_of = [](const std::string& s) { return s.size() <= 3 ? std::stoi(s) : 10000; };
    int value = value_of(digits);
    std::size_t value_b = b, value_e = e;
    while (!plausible_limit(value) && digits.size() > 1 && (converted.back() || converted.front())) {
      if (converted.back()) {
        digits.pop_back();
        converted.pop_back();
        --value_e;
      } else {
        digits.erase(digits.begin());
        converted.erase(converted.begin());
        ++value_b;
      }
      value = value_of(digits);
    }
    const auto index = static_cast<int>(spans_.size());
    spans_.push_back({b, e, kCount, value, value_b, value_e});
    for (std::size_t k = b; k < e; ++k) owner_[k] = index;
  }

  std::string compact_;
  std::vector<std::size_t> source_;  // byte offset in the scanned text of each character of compact_
  std::string canon_;
  std::vector<bool> boundary_;
  std::vector<int> owner_;
  std::vector<Span> spans_;
};

const char* keyword_word(Kw kw) {
  switch (kw) {
    case kSpeedLimit:
      return "SPEED LIMIT";
    case kReducedSpeed:
      return "REDUCED SPEED";
    case kReduceSpeed:
      return "REDUCE SPEED";
    case kSpeed:
      return "SPEED";
    case kLimit:
      return "LIMIT";
    case kMph:
      return "MPH";
    case kKmh:
      return "KMH";
    case kAhead:
      return "AHEAD";
    case kWorkZone:
      return "WORK ZONE";
    case kRoadWork:
      return "ROAD WORK";
    case kEnd:
      return "END";
    case kWorkersPresent:
      return "WHEN WORKERS PRESENT";
    case kWhenFlashing:
      return "WHEN FLASHING";
    case kSlow:
      return "SLOW";
    case kLaneClosed:
      return "LANE CLOSED";
    case kLane:
      return "LANE";
    case kClosed:
      return "CLOSED";
    case kFlagger:
      return "FLAGGER";
    case kFines:
      return "FINES";
    case kMinimum:
      return "MINIMUM";
    case kMaximum:
      return "MAXIMUM";
    case kDistance:
      return "DISTANCE";
    case kNext:
      return "NEXT";
    case kTrucks:
      return "TRUCKS";
    case kNight:
      return "NIGHT";
    case kYourSpeed:
      return "YOUR SPEED";
    case kCount:
      break;
  }
  return "";
}

}  // namespace

bool plausible_limit(int mph) { return mph >= 5 && mph <= 85 && mph % 5 == 0; }

bool lost_leading_digits(int read, int value) {
  const std::string r = std::to_string(read), v = std::to_string(value);
  return v.size() > r.size() && v.ends_with(r);
}

SpeedText parse_speed_text(std::string_view text, const TextContext& context) {
  Scanner scan(text);
  scan.match_keywords();
  scan.match_numbers();
  const auto& spans = scan.spans();

  SpeedText out;
  for (const auto& s : spans) {
    if (!out.normalized.empty()) out.normalized += ' ';
    out.normalized += s.kw == kCount ? std::to_string(s.value) : keyword_word(s.kw);
  }

  // A number's role comes from its neighbours: after LIMIT or before MPH it is a speed; before MILES/FT or
  // after NEXT it is a distance; otherwise it is a bare numeral.
  std::optional<int> slot_value;
  std::optional<int> bare_value;
  const Span* slot_span = nullptr;
  const Span* bare_span = nullptr;
  int bare_count = 0;
  bool unit_value = false;
  for (std::size_t i = 0; i < spans.size(); ++i) {
    if (spans[i].kw != kCount) continue;
    const Kw prev = i > 0 ? spans[i - 1].kw : kCount;
    const Kw next = i + 1 < spans.size() ? spans[i + 1].kw : kCount;
    if (next == kDistance || prev == kNext || next == kKmh) continue;
    const bool after_limit = prev == kLimit || prev == kSpeedLimit || prev == kReducedSpeed;
    const bool before_unit = next == kMph;
    if (after_limit || before_unit) {
      if (!slot_value || after_limit) {
        slot_value = spans[i].value;
        slot_span = &spans[i];
      }
      unit_value |= before_unit;
    } else {
      bare_value = spans[i].value;
      bare_span = &spans[i];
      ++bare_count;
    }
  }
  std::optional<int> candidate = slot_value;
  const Span* candidate_span = slot_span;
  const bool bare = !candidate && bare_count == 1;
  if (bare) {
    candidate = bare_value;
    candidate_span = bare_span;
  }

  out.limit_phrase = scan.has(kSpeedLimit) || scan.has(kLimit);
  out.advisory_phrase = scan.has(kSlow) || scan.has(kReduceSpeed);
  out.work_zone = scan.has(kWorkZone);
  out.fines = scan.has(kFines);
  const bool pending_phrase = scan.has(kAhead) && (out.limit_phrase || scan.has(kReducedSpeed));
  const bool reduced = scan.has(kReducedSpeed);
  if (scan.has(kWorkersPresent))
    out.condition = "workers_present";
  else if (scan.has(kWhenFlashing))
    out.condition = "when_flashing";

  if (scan.has(kEnd) && (scan.has(kRoadWork) || scan.has(kWorkZone)))
    out.cue = ZoneCue::kEndRoadWork;
  else if (scan.has(kRoadWork))
    out.cue = ZoneCue::kRoadWorkAhead;
  else if (scan.has(kLaneClosed) || (scan.has(kLane) && scan.has(kClosed)))
    out.cue = ZoneCue::kLaneClosed;
  else if (scan.has(kFlagger))
    out.cue = ZoneCue::kFlaggerAhead;
  else if (scan.has(kWorkZone))
    out.cue = ZoneCue::kWorkZone;

  auto finish = [&](ReadingClass cls, std::string reason) {
    out.cls = cls;
    out.reason = std::move(reason);
    if (out.cls == ReadingClass::kNone && out.cue != ZoneCue::kNone) {
      out.cls = ReadingClass::kZoneCue;
      out.reason = std::string("zone cue ") + to_string(out.cue);
    }
    return out;
  };

  if (context.overlay) {
    out.overlay = true;
    return finish(ReadingClass::kNone, "camera overlay text");
  }
  if (scan.has(kMinimum)) return finish(ReadingClass::kNone, "minimum-speed sign");
  if (scan.has(kTrucks) || scan.has(kNight))
    return finish(ReadingClass::kNone, "limit for trucks or night only");
  if (scan.has(kYourSpeed)) return finish(ReadingClass::kNone, "speed feedback sign");
  if (scan.has(kKmh)) return finish(ReadingClass::kNone, "km/h value");

  if (candidate && !plausible_limit(*candidate)) {
    out.rejected_values.push_back(*candidate);
    spdlog::debug("speed text '{}': {} is not a posted limit (5-85, steps of 5)", text, *candidate);
    candidate.reset();
  }

  if (!candidate) {
    if (!out.rejected_values.empty())
      return finish(ReadingClass::kNone, "implausible value " + std::to_string(out.rejected_values.front()));
    if (pending_phrase) return finish(ReadingClass::kPending, "limit ahead, value not read");
    if (out.advisory_phrase) return finish(ReadingClass::kAdvisory, "advisory phrase");
    return finish(ReadingClass::kNone, out.limit_phrase ? "limit phrase without value" : "no speed text");
  }

  const bool warning_colour = context.colour == SignColour::kYellow || context.colour == SignColour::kOrange;
  const bool static_sign = context.kind == SignKind::kStaticSign || context.kind == SignKind::kR2_1 ||
                           context.kind == SignKind::kUnknown;
  out.value_mph = candidate;
  std::tie(out.value_begin, out.value_end) = scan.value_bytes(*candidate_span);
  if (pending_phrase || (reduced && !out.advisory_phrase))
    return finish(ReadingClass::kPending, "limit ahead (W3-5)");
  if (warning_colour && static_sign) {
    if (out.limit_phrase)
      return finish(ReadingClass::kPending, "speed limit on a warning-coloured sign (W3-5)");
    return finish(ReadingClass::kAdvisory, "speed on a warning-coloured sign (W13-1P)");
  }
  if (out.advisory_phrase) return finish(ReadingClass::kAdvisory, "advisory phrase with speed");
  const bool regulatory = out.limit_phrase || (bare && context.kind == SignKind::kR2_1);
  if (regulatory) {
    if (!out.condition.empty()) return finish(ReadingClass::kConditional, "limit " + out.condition);
    return finish(ReadingClass::kRegulatory,
                  out.limit_phrase ? "SPEED LIMIT phrase" : "numeral on an R2-1 sign");
  }
  // A number without a regulatory phrase may be a message-board phase or a digital sign's numerals: only
  // their temporal fusion, which knows the other phases, may promote it.
  (void)unit_value;
  return finish(ReadingClass::kValueOnly, "speed value without regulatory phrase");
}

const char* to_string(ReadingClass cls) {
  switch (cls) {
    case ReadingClass::kNone:
      return "none";
    case ReadingClass::kRegulatory:
      return "regulatory";
    case ReadingClass::kPending:
      return "pending";
    case ReadingClass::kConditional:
      return "conditional";
    case ReadingClass::kAdvisory:
      return "advisory";
    case ReadingClass::kZoneCue:
      return "zone_cue";
    case ReadingClass::kValueOnly:
      return "value_only";
  }
  return "none";
}

const char* to_string(ZoneCue cue) {
  switch (cue) {
    case ZoneCue::kNone:
      return "none";
    case ZoneCue::kRoadWorkAhead:
      return "road_work_ahead";
    case ZoneCue::kEndRoadWork:
      return "end_road_work";
    case ZoneCue::kLaneClosed:
      return "lane_closed";
    case ZoneCue::kFlaggerAhead:
      return "flagger_ahead";
    case ZoneCue::kWorkZone:
      return "work_zone";
  }
  return "none";
}

const char* to_string(SignColour colour) {
  switch (colour) {
    case SignColour::kUnknown:
      return "unknown";
    case SignColour::kWhite:
      return "white";
    case SignColour::kYellow:
      return "yellow";
    case SignColour::kOrange:
      return "orange";
    case SignColour::kDark:
      return "dark";
  }
  return "unknown";
}

const char* to_string(SignKind kind) {
  switch (kind) {
    case SignKind::kUnknown:
      return "unknown";
    case SignKind::kStaticSign:
      return "static_sign";
    case SignKind::kR2_1:
      return "r2_1";
    case SignKind::kDigitalSign:
      return "digital_sign";
    case SignKind::kMessageBoard:
      return "message_board";
  }
  return "unknown";
}

}  // namespace workzone
