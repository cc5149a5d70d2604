#include "workzone/speed/sign_reader.hpp"

#include <algorithm>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "workzone/speed/grey_histogram.hpp"

namespace workzone {

SignReading make_reading(std::vector<TextLine> lines, const TextContext& context) {
  SignReading r;
  float weight = 0;
  float sum = 0;
  // Each byte of the joined text with the confidence of the character it belongs to.
  std::vector<float> byte_confidence;
  for (const auto& l : lines) {
    if (!r.text.empty()) {
      r.text += ' ';
      byte_confidence.push_back(1.0F);
    }
    const std::string& t = l.text.text;
    std::size_t character = 0;
    for (std::size_t at = 0; at < t.size(); ++at) {
      const bool continuation = (static_cast<unsigned char>(t[at]) & 0xC0U) == 0x80U;
      if (!continuation && at > 0) ++character;
      byte_confidence.push_back(character < l.text.char_confidences.size()
                                    ? l.text.char_confidences[character]
                                    : l.text.confidence);
    }
    r.text += t;
    const auto n = static_cast<float>(std::max<std::size_t>(1, l.text.char_confidences.size()));
    sum += l.text.confidence * n;
    weight += n;
    r.box = r.box.area() > 0 ? (r.box | l.box.bounds()) : l.box.bounds();
  }
  r.confidence = weight > 0 ? sum / weight : 0.0F;
  r.lines = std::move(lines);
  r.parsed = parse_speed_text(r.text, context);
  if (r.parsed.value_mph && r.parsed.value_end <= byte_confidence.size()) {
    r.parsed.value_confidence = 1.0F;
    for (std::size_t at = r.parsed.value_begin; at < r.parsed.value_end; ++at)
      r.parsed.value_confidence = std::min(r.parsed.value_confidence, byte_confidence[at]);
  }
  r.colour = context.colour;
  return r;
}

namespace {

bool has_value(const SignReading& r) { return r.parsed.value_mph.has_value(); }

TextBox box_of(const cv::Rect& r) {
  TextBox box;
  box.corners = {cv::Point2f(r.tl()), cv::Point2f(static_cast<float>(r.br().x), static_cast<float>(r.y)),
                 cv::Point2f(r.br()), cv::Point2f(static_cast<float>(r.x), static_cast<float>(r.br().y))};
  box.score = 1.0F;
  return box;
}

/// One line of LED dot-matrix glyphs, prepared to be read as strokes: upscaled to 64 px, then blurred by
/// about a dot pitch (`coarse` times more for dots that are far apart).
cv::Mat dot_matrix_line(const cv::Mat& bgr, double coarse = 1.0) {
  cv::Mat line;
  const double scale = std::max(1.0, 64.0 / bgr.rows);
  cv::resize(bgr, line, cv::Size(), scale, scale, cv::INTER_CUBIC);
  cv::GaussianBlur(line, line, cv::Size(), std::max(1.0, coarse * line.rows / 35.0));
  return line;
}

/// Where a digital sign's text is in a crop: the rows of its LED panel and of the printed legend lines above.
struct DigitalSignLayout {
  cv::Range panel;
  std::vector<cv::Range> legend;  // top to bottom; empty when no face with text stands above the panel
};

/// Rows are classified by their middle columns: blank face (mostly white), panel (unlit LEDs, dark, and lit
/// amber dots, saturated) or text (the printed legend: white with strokes that are grey at small sizes).
/// The panel is the longest run of panel rows in the lower part of the crop, across gaps of a few rows: a
/// row of lit white LEDs looks like face or text (a rolling-shutter band had split a panel of 27 rows into
/// runs of 4 and 16, and the legend taken from the shorter panel height was read as "M UMIT"). The legend
/// lines are the runs of text rows right above it, split by blank rows.
std::optional<DigitalSignLayout> digital_sign_layout(const cv::Mat& bgr) {
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  const int x0 = bgr.cols / 4, x1 = bgr.cols - bgr.cols / 4;
  if (x1 - x0 < 2 || bgr.rows < 8) return std::nullopt;
  // At night the face is grey, not white (95th percentile of V over unsaturated pixels 158-162 on generated
  // night signs, 238-249 by day), and two rules below change with it.
  cv::Mat hsv_planes[3];
  cv::split(hsv, hsv_planes);
  const bool dim_face = GreyHistogram(hsv_planes[2], hsv_planes[1] < 70).percentile(0.95) < 190;
  enum class Row { kBlank, kText, kPanel };
  std::vector<Row> row(static_cast<std::size_t>(bgr.rows));
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* p = hsv.ptr<cv::Vec3b>(y);
    int white = 0, led = 0, grey = 0, saturated = 0;
    for (int x = x0; x < x1; ++x) {
      white += p[x][2] > 140 && p[x][1] < 70;
      led += p[x][2] < 70 || p[x][1] >= 100;
      grey += p[x][2] >= 70 && p[x][1] < 70;
      saturated += p[x][1] >= 100;
    }
    const double n = x1 - x0;
    const double w = white / n, l = led / n;
    // A dim face's legend rows hold half a row of dark strokes and looked like panel rows, so LIMIT joined
    // the panel and no legend was left above it. They still show face between the strokes: grey 0.3-0.6
    // of the row and saturated 0.03-0.21 on unseen night drive 800, where panel rows (black, amber, and
    // near-black noise that reads as saturated) are saturated 0.56-1.0 and grey 0-0.13. By day lit white
    // LEDs are grey too: for every face, the rule failed Led.WhiteLedDigitalSignLegendAndPanelAreFound.
    const bool legend_like = dim_face && grey >= 0.25 * n && saturated < 0.3 * n;
    // Blank face is all white: the strokes of a legend 100 px tall cross only 15-25% of a row, and at 0.75
    // most rows of SPEED counted as blank, so no legend line was long enough to be read. A dim face is
    // never white: there blank is all grey with no dark, which also ends the panel at the face's bottom edge
    // before the post and grass below, as dark as the panel at night.
    const bool face_grey = dim_face && grey >= 0.9 * n && led <= 0.05 * n;
    row[static_cast<std::size_t>(y)] = w >= 0.9 || face_grey      ? Row::kBlank
                                       : l >= 0.4 && !legend_like ? Row::kPanel
                                                                  : Row::kText;
  }
  const auto is = [&](int y, Row r) { return row[static_cast<std::size_t>(y)] == r; };
  const int max_gap = std::max(2, bgr.rows / 12);
  // Blank face between two runs of panel rows is the gap between the legend and the panel: close up, the
  // black strokes of LIMIT fill 40% of a row and look like panel rows themselves. The gap is ~3% of the
  // sign's height, so a run of rows/40 let it through in a crop 1.2 times the sign (unseen 800 at 140 px).
  const int max_blank = std::max(1, bgr.rows / 80);
  int best_top = -1, best_len = 0;
  for (int y = bgr.rows / 4; y < bgr.rows;) {
    if (!is(y, Row::kPanel)) {
      ++y;
      continue;
    }
    int e = y + 1, last = y, blank_run = 0;  // last panel row so far
    while (e < bgr.rows && e - last <= max_gap && blank_run <= max_blank) {
      if (is(e, Row::kPanel)) last = e;
      blank_run = is(e, Row::kBlank) ? blank_run + 1 : 0;
      ++e;
    }
    if (last + 1 - y > best_len) best_top = y, best_len = last + 1 - y;
    y = last + 1;
  }
  if (best_top < 0 || best_len < bgr.rows / 5) return std::nullopt;
  DigitalSignLayout layout{cv::Range(best_top, best_top + best_len), {}};
  // Up from the panel: at most two lines, each a run of rows that are not blank face. A line's rows may look
  // like panel rows (close up, the strokes of LIMIT fill 40% of a row); the sign's dark top border is the
  // run that reaches the top without blank face above it.
  const int limit = std::max(0, best_top - 3 * best_len / 2);
  int y = best_top - 1;
  std::vector<cv::Range> lines;
  while (y >= limit && lines.size() < 2) {
    while (y >= limit && is(y, Row::kBlank)) --y;
    if (y < limit) break;
    const int bottom = y + 1;
    int panel_rows = 0;
    while (y >= limit && !is(y, Row::kBlank)) panel_rows += is(y--, Row::kPanel);
    const cv::Range run(y + 1, bottom);
    if (y < limit && 2 * panel_rows > run.size()) break;  // the top border
    // A row or two of text just above the panel is its anti-aliased top edge, not a line of the legend.
    if (run.size() >= std::max(2, best_len / 6)) lines.insert(lines.begin(), run);
  }
  int face_rows = 0;
  for (const auto& l : lines) face_rows += l.size();
  if (face_rows < best_len / 4) return std::nullopt;
  // Two lines merged into one run (no blank row between them at this size) are split in the middle.
  if (lines.size() == 1 && lines[0].size() >= best_len / 2 && lines[0].size() >= 4)
    lines = {cv::Range(lines[0].start, lines[0].start + lines[0].size() / 2),
             cv::Range(lines[0].start + lines[0].size() / 2, lines[0].end)};
  layout.legend = std::move(lines);
  return layout;
}

/// Lit text lines of a dark LED board, inside its panel: runs of rows holding lit dots once a vertical
/// closing has joined a glyph's dot rows; each with the columns it spans.
std::vector<cv::Rect> led_text_lines(const cv::Mat& crop) {
  cv::Mat full_grey;
  cv::cvtColor(crop, full_grey, cv::COLOR_BGR2GRAY);
  // Only the dark panel: the crop's margin shows daylight scenery brighter than any LED. The panel is the
  // largest dark component once closing has bridged the lit text.
  cv::Mat dark = full_grey < 60;
  const int kernel = std::max(3, crop.rows / 12) | 1;
  // Zero outside the crop: a panel grown to the crop's edge must shrink back from it.
  cv::morphologyEx(dark, dark, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {kernel, kernel}),
                   cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(dark, labels, stats, centroids, 8, CV_32S);
  int best = 0;
  for (int i = 1; i < n; ++i)
    if (best == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
  if (best == 0 || 5 * static_cast<std::size_t>(stats.at<int>(best, cv::CC_STAT_AREA)) < crop.total())
    return {};
  const cv::Rect panel(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
                       stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
  const cv::Mat bgr = crop(panel);
  const cv::Mat grey = full_grey(panel);
  // The panel's own pixels: its component with the lit text inside it filled in. Its bounding box also
  // holds scenery beside the board's corners or mast, and at night that sky (grey 110-150) is brighter than
  // amber LEDs (60-100 on a black of ~7): a threshold taken over the box made the sky the "text lines", and
  // a legible SPEED LIMIT board 60-90 px tall read as "".
  cv::Mat face = cv::Mat::zeros(panel.size(), CV_8U);
  std::vector<std::vector<cv::Point>> outline;
  cv::findContours(labels(panel) == best, outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(face, outline, -1, cv::Scalar(255), cv::FILLED);
  // A board line is 7 dot rows on a 9-row pitch and a two-line board ~20 pitches tall.
  const double pitch = bgr.rows / 20.0;
  // The face is taken 1.5 pitches in from its edge. At night the scenery around a board is as dark as its
  // panel and joins it, and the lit windows, sky or lamps that the closing takes into the face's edge (grey
  // 100-160) outshine its amber dots (30-70): half their grey was above every dot, and boards 59-68 px tall
  // with a legible "25 MPH" gave no line at all. Lit there, they made lines of their own, or stretched the
  // legend's across the crop. The generated boards' legends keep 3.4 pitches (0.27 of 1.6 m) from the
  // face's edge; a board whose text came nearer than 1.5 would lose those rows.
  const int inset = std::max(1, cvRound(1.5 * pitch));
  cv::erode(face, face, cv::getStructuringElement(cv::MORPH_RECT, {2 * inset + 1, 2 * inset + 1}),
            cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  if (cv::countNonZero(face) == 0) return {};
  double max_v = 0;
  cv::minMaxLoc(grey, nullptr, &max_v, nullptr, nullptr, face);
  // Lit is relative to the panel's black (its 25th percentile), 30 grey levels above it (4 sigma of the
  // noise of a night frame), and to its brightest dots. A fixed floor of 40 was above half the dots of a
  // night board (grey 30-55 over a black of 1).
  // Single frames of the 27 boards of the unseen board and degraded drives, up to 72 px, with both
  // changes: the phase shown read in 63 -> 96 of 252 degraded frames (455 of 735 clear ones, as before);
  // values read right 206 -> 231, wrong 18 -> 20 (at 0.75 sure or more, 5 -> 8).
  const double black = GreyHistogram(grey, face).percentile(0.25);
  const cv::Mat lit = (grey > std::max(black + 30.0, 0.5 * max_v)) & face;
  // Closing over about a pitch joins a glyph's dot rows but not the two-pitch gap between lines.
  cv::Mat joined;
  cv::morphologyEx(lit, joined, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_RECT, {1, std::max(1, cvRound(1.2 * pitch))}));
  cv::Mat profile;
  cv::reduce(joined / 255, profile, 1, cv::REDUCE_SUM, CV_32F);
  std::vector<cv::Range> runs;
  for (int y = 0; y < bgr.rows;) {
    if (profile.at<float>(y) <= 0.03F * static_cast<float>(bgr.cols)) {
      ++y;
      continue;
    }
    int e = y;
    while (e < bgr.rows && profile.at<float>(e) > 0.03F * static_cast<float>(bgr.cols)) ++e;
    // Two partial glyph rows (a rolling-shutter band left the middle dark) are one line.
    if (!runs.empty() && runs.back().size() < 4 * pitch && e - y < 4 * pitch &&
        e - runs.back().start < 8 * pitch)
      runs.back().end = e;
    else
      runs.emplace_back(y, e);
    y = e;
  }
  std::erase_if(runs, [&](const cv::Range& r) { return r.size() < 2 * pitch || r.size() < 3; });
  // A run taller than a line (7 pitches) by more than the closing can add is two lines whose gap blur or
  // compression filled: at 28-49 px a clear board's two lines were one run, and the recogniser takes such a
  // block for one CJK glyph ("25 MPH" read as "福"). It is split at its faintest row in its middle 40%, when
  // that row is nearly unlit (a gap, not the middle of a tall glyph). Single frames of the 27 boards of the
  // unseen board and degraded drives, up to 72 px: read (the value or SPEED LIMIT of the phase shown) in
  // 392 -> 455 of 735 clear frames and 54 -> 63 of 252 degraded ones; values read right 170 -> 206, wrong
  // 16 -> 18 (the same 5 of them at 0.75 sure or more).
  cv::Mat lit_rows;
  cv::reduce(lit / 255, lit_rows, 1, cv::REDUCE_SUM, CV_32F);
  std::vector<cv::Range> split;
  for (const cv::Range& r : runs) {
    if (r.size() < 4 || r.size() <= 9 * pitch) {  // below 4 rows a half could be empty
      split.push_back(r);
      continue;
    }
    const int lo = r.start + r.size() * 3 / 10, hi = r.end - r.size() * 3 / 10;
    int cut = lo;
    for (int y = lo; y < hi; ++y)
      if (lit_rows.at<float>(y) < lit_rows.at<float>(cut)) cut = y;
    double above = 0, below = 0;
    cv::minMaxLoc(lit_rows.rowRange(r.start, cut), nullptr, &above);
    cv::minMaxLoc(lit_rows.rowRange(cut + 1, r.end), nullptr, &below);
    if (lit_rows.at<float>(cut) > 0.3 * std::min(above, below)) {
      split.push_back(r);
      continue;
    }
    split.emplace_back(r.start, cut);
    split.emplace_back(cut + 1, r.end);
  }
  runs = std::move(split);
  std::vector<cv::Rect> lines;
  const cv::Rect all(0, 0, bgr.cols, bgr.rows);
  for (const cv::Range& r : runs) {
    cv::Mat cols;
    cv::reduce(lit.rowRange(r) / 255, cols, 0, cv::REDUCE_SUM, CV_32F);
    int x0 = -1, x1 = -1;
    for (int x = 0; x < bgr.cols; ++x)
      if (cols.at<float>(x) > 0) x1 = x, x0 = x0 < 0 ? x : x0;
    if (x0 < 0) continue;
    const int m = std::max(2, r.size() / 3);
    const cv::Rect line = cv::Rect(x0 - m, r.start - m, x1 - x0 + 1 + 2 * m, r.size() + 2 * m) & all;
    lines.push_back(line + panel.tl());
  }
  return lines;
}

// Lit text on a board's face washed grey by low sun: the sign colour test sees a light, unsaturated region
// and says white, and the board's text is read as a printed sign's (unseen glare drive 811's board 45: its
// "45 MPH" phase read twice at 0.92-0.96 and its SPEED LIMIT five times, and nothing confirmed). Its polarity
// tells it apart: a board's lit strokes are the bright minority (at most 0.35 of the region above Otsu's
// threshold), tinted, over a light grey face; a printed sign's bright pixels are its face, and its dark ones
// its text. On the full-frame readings of 6 drives (daylight, night, glare): glared boards' text 0.17-0.31 of
// the region at saturation 28-48 over a face of grey 139-179 and saturation 12-23; the white signs with as
// few bright pixels (night, a far sign among scenery) at saturation 12-21 over grey 41-83; yellow plaques and
// every other white sign 0.42-0.76 bright.
bool washed_led_text(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.channels() != 3) return false;
  cv::Mat grey, hsv, lit;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::threshold(grey, lit, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  const int n = cv::countNonZero(lit);
  if (n == 0 || n > 0.35 * static_cast<double>(lit.total())) return false;
  const cv::Mat face = ~lit;
  const double lit_saturation = cv::mean(hsv, lit)[1], face_saturation = cv::mean(hsv, face)[1];
  const double lit_grey = cv::mean(grey, lit)[0], face_grey = cv::mean(grey, face)[0];
  return lit_saturation >= 25.0 && face_grey >= 110.0 && face_saturation < 40.0 &&
         lit_grey - face_grey >= 40.0;
}

}  // namespace

SignColour estimate_sign_colour(const cv::Mat& bgr) {
  if (bgr.empty()) return SignColour::kUnknown;
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  int white = 0, yellow = 0, orange = 0, dark = 0, total = 0;
  for (int y = 0; y < hsv.rows; ++y) {
    const auto* p = hsv.ptr<cv::Vec3b>(y);
    for (int x = 0; x < hsv.cols; ++x) {
      const int h = p[x][0], s = p[x][1], v = p[x][2];
      ++total;
      if (v < 70) {
        ++dark;
      } else if (s < 70 && v > 120) {
        ++white;
      } else if (s > 90 && h >= 18 && h <= 35) {
        ++yellow;
      } else if (s > 110 && h >= 4 && h < 18) {
        ++orange;
      }
    }
  }
  if (total == 0) return SignColour::kUnknown;
  const int best = std::max({white, yellow, orange});
  // Text and the border are dark, so a light sign still shows a majority of its background colour among
  // the light pixels; a board that is mostly dark is an LED board.
  if (dark > total * 6 / 10) return SignColour::kDark;
  if (best < total / 4) return SignColour::kUnknown;
  if (best == white) return SignColour::kWhite;
  return best == yellow ? SignColour::kYellow : SignColour::kOrange;
}

SignColour estimate_text_colour(const cv::Mat& bgr) {
  const SignColour colour = estimate_sign_colour(bgr);
  if ((colour == SignColour::kWhite || colour == SignColour::kUnknown) && washed_led_text(bgr))
    return SignColour::kDark;
  return colour;
}

std::vector<std::vector<std::size_t>> group_sign_lines(const std::vector<TextLine>& lines) {
  const std::size_t n = lines.size();
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const cv::Rect2f a = lines[i].box.bounds();
    for (std::size_t j = i + 1; j < n; ++j) {
      const cv::Rect2f b = lines[j].box.bounds();
      const float overlap = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
      const float gap = std::max(a.y, b.y) - std::min(a.y + a.height, b.y + b.height);
      const float hmax = std::max(a.height, b.height);
      const float hmin = std::min(a.height, b.height);
      // R2-1 numerals are about twice the height of SPEED LIMIT, so the size ratio is generous.
      if (overlap > 0.3F * std::min(a.width, b.width) && gap < 1.2F * hmax && hmax < 3.5F * hmin)
        parent[root(i)] = root(j);
    }
  }
  std::vector<std::vector<std::size_t>> groups;
  std::vector<int> index(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = root(i);
    if (index[r] < 0) {
      index[r] = static_cast<int>(groups.size());
      groups.emplace_back();
    }
    groups[static_cast<std::size_t>(index[r])].push_back(i);
  }
  return groups;
}

PreparedCrop prepare_crop(const cv::Mat& bgr, int min_height) {
  PreparedCrop out;
  out.image = bgr;
  if (min_height > 0 && bgr.rows < min_height) {
    out.scale = static_cast<double>(min_height) / bgr.rows;
    cv::resize(bgr, out.image, cv::Size(), out.scale, out.scale, cv::INTER_CUBIC);
  }
  out.pad = std::max(8, out.image.rows / 10);
  cv::copyMakeBorder(out.image, out.image, out.pad, out.pad, out.pad, out.pad, cv::BORDER_REPLICATE);
  return out;
}

Result<SignReading> SignReader::read_crop(const cv::Mat& bgr, SignKind kind, SignColour colour) {
  if (bgr.empty()) return fail("empty sign crop");
  if (colour == SignColour::kUnknown) colour = estimate_sign_colour(bgr);
  const TextContext context{colour, kind, false};
  const PreparedCrop input = prepare_crop(bgr, config_.crop_min_height);
  auto lines = ocr_.read(input.image);
  if (!lines) return tl::unexpected(lines.error());
  for (auto& line : *lines) {
    for (auto& c : line.box.corners) {
      c.x = static_cast<float>((static_cast<double>(c.x) - input.pad) / input.scale);
      c.y = static_cast<float>((static_cast<double>(c.y) - input.pad) / input.scale);
    }
  }
  SignReading reading = make_reading(std::move(*lines), context);
  if (kind != SignKind::kR2_1 || has_value(reading)) return reading;

  // The numeral fills the lower half of an R2-1; reading it as one line avoids detector misses on worn or
  // tiny signs.
  const cv::Rect numeral(cvRound(bgr.cols * 0.08), cvRound(bgr.rows * 0.42), cvRound(bgr.cols * 0.84),
                         cvRound(bgr.rows * 0.50));
  cv::Mat part = bgr(numeral & cv::Rect(0, 0, bgr.cols, bgr.rows));
  auto text = ocr_.recognizer().recognize(part);
  if (!text) return tl::unexpected(text.error());
  SignReading retry = make_reading({TextLine{box_of(numeral), std::move(*text)}}, context);
  return has_value(retry) ? retry : reading;
}

Result<std::optional<SignReading>> SignReader::read_digital_sign(const cv::Mat& bgr) {
  if (bgr.empty()) return fail("empty sign crop");
  const auto layout = digital_sign_layout(bgr);
  if (!layout) return std::optional<SignReading>();
  const cv::Rect all(0, 0, bgr.cols, bgr.rows);
  const int x0 = bgr.cols / 12, width = bgr.cols - bgr.cols / 6;
  const cv::Rect panel = cv::Rect(x0, layout->panel.start, width, layout->panel.size()) & all;
  if (panel.height < 2) return std::optional<SignReading>();
  std::vector<TextLine> lines;
  for (const cv::Range& r : layout->legend) {
    // A margin of face around the strokes, as the recogniser was trained on.
    const int pad = std::max(1, r.size() / 4);
    const cv::Rect line = cv::Rect(x0, r.start - pad, width, r.size() + 2 * pad) & all;
    if (line.height < 3) continue;
    auto text = ocr_.recognizer().recognize(bgr(line));
    if (!text) return tl::unexpected(text.error());
    lines.push_back({box_of(line), std::move(*text)});
  }
  // Up to 20 px tall a panel's dots are already blurred together by the upscaling; above it they stand apart
  // and need more blur to read as strokes (50% more from 30 px). Measured on generated drives, dev seeds
  // 11-25: 44 -> 48 of 60 digital signs confirmed (25% more: 48 too); degraded seeds 11-15: 2 -> 1 of 10
  // digital signs (a blurred drive, blurred again; 25% more kept it). Single-frame crops: 25% more read one
  // wrong two-digit value (65 for 55), 50% more none.
  const double coarse = std::clamp(panel.height / 20.0, 1.0, 1.5);
  auto digit_text = ocr_.recognizer().recognize(dot_matrix_line(bgr(panel), coarse));
  if (!digit_text) return tl::unexpected(digit_text.error());
  lines.push_back({box_of(panel), std::move(*digit_text)});
  return std::optional<SignReading>(
      make_reading(std::move(lines), {SignColour::kWhite, SignKind::kDigitalSign, false}));
}

Result<std::optional<SignReading>> SignReader::read_led_board(const cv::Mat& bgr) {
  if (bgr.empty()) return fail("empty board crop");
  const std::vector<cv::Rect> rects = led_text_lines(bgr);
  if (rects.empty() || rects.size() > 3) return std::optional<SignReading>();
  std::vector<TextLine> lines;
  for (const cv::Rect& rect : rects) {
    auto text = ocr_.recognizer().recognize(dot_matrix_line(bgr(rect)));
    if (!text) return tl::unexpected(text.error());
    lines.push_back({box_of(rect), std::move(*text)});
  }
  return std::optional<SignReading>(
      make_reading(std::move(lines), {SignColour::kDark, SignKind::kMessageBoard, false}));
}

namespace {

// Every sign-like text group of a frame's lines; text in its top and bottom bands on a non-sign background
// is a camera overlay.
std::vector<SignReading> group_readings(const cv::Mat& bgr, const std::vector<TextLine>& lines) {
  std::vector<SignReading> out;
  const cv::Rect frame(0, 0, bgr.cols, bgr.rows);
  for (const auto& group : group_sign_lines(lines)) {
    std::vector<TextLine> members;
    cv::Rect2f bounds;
    for (std::size_t i : group) {
      members.push_back(lines[i]);
      bounds = bounds.area() > 0 ? (bounds | lines[i].box.bounds()) : lines[i].box.bounds();
    }
    const float margin = 0.25F * bounds.height;
    const cv::Rect region = cv::Rect(cv::Rect2f(bounds.x - margin, bounds.y - margin,
                                                bounds.width + 2 * margin, bounds.height + 2 * margin)) &
                            frame;
    const SignColour colour = region.area() > 0 ? estimate_text_colour(bgr(region)) : SignColour::kUnknown;
    const bool in_band = bounds.y + bounds.height < 0.12F * static_cast<float>(bgr.rows) ||
                         bounds.y > 0.88F * static_cast<float>(bgr.rows);
    const bool sign_colour =
        colour == SignColour::kWhite || colour == SignColour::kYellow || colour == SignColour::kOrange;
    out.push_back(make_reading(std::move(members), {colour, SignKind::kUnknown, in_band && !sign_colour}));
  }
  return out;
}

}  // namespace

Result<std::vector<SignReading>> SignReader::read_frame(const cv::Mat& bgr) {
  if (bgr.empty()) return fail("empty image");
  auto lines = ocr_.read(bgr);
  if (!lines) return tl::unexpected(lines.error());
  return group_readings(bgr, *lines);
}

Result<std::vector<SignReading>> SignReader::read_window(const cv::Mat& bgr, const cv::Rect& window) {
  const cv::Rect r = window & cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (r.area() <= 0) return fail("empty window");
  // Upscaled to the detector's input side, so its text is detected at that many more pixels; at most 3x,
  // past which a small frame's window is only blur.
  const double scale = std::min(3.0, config_.det_max_side / static_cast<double>(std::max(r.width, r.height)));
  cv::Mat zoomed;
  if (scale > 1.0)
    cv::resize(bgr(r), zoomed, cv::Size(), scale, scale, cv::INTER_CUBIC);
  else
    zoomed = bgr(r);
  auto lines = ocr_.read(zoomed);
  if (!lines) return tl::unexpected(lines.error());
  const float inv = scale > 1.0 ? static_cast<float>(1.0 / scale) : 1.0F;
  const cv::Point2f origin(static_cast<float>(r.x), static_cast<float>(r.y));
  for (TextLine& line : *lines)
    for (auto& c : line.box.corners) c = c * inv + origin;
  return group_readings(bgr, *lines);
}

Result<std::vector<SignReading>> SignReader::read_photo(const cv::Mat& bgr) {
  auto readings = read_frame(bgr);
  if (!readings) return readings;
  const cv::Rect frame(0, 0, bgr.cols, bgr.rows);
  for (SignReading& r : *readings) {
    // LED text is read line by line in video (read_led_board); a camera overlay is never a sign.
    if (r.parsed.overlay || r.colour == SignColour::kDark) continue;
    if (!r.parsed.value_mph && !r.parsed.limit_phrase) continue;
    const cv::Rect text = cv::Rect(r.box) & frame;
    const float m = 0.2F * r.box.height;
    const cv::Rect face =
        cv::Rect(cv::Rect2f(r.box.x - m, r.box.y - m, r.box.width + 2 * m, r.box.height + 2 * m)) & frame;
    if (text.area() <= 0 || face.area() <= 0) continue;
    // The sign's colour is that of the face between its lines: read_frame's region reaches past a tight
    // sign, and yellow-green foliage behind a real R2-1 (a shared crop pasted into a dash-cam frame) made it
    // a yellow W3-5, whose SPEED LIMIT 65 is only pending.
    SignColour colour = estimate_sign_colour(bgr(text));
    if (colour == SignColour::kUnknown || colour == SignColour::kDark) colour = r.colour;
    auto again = read_crop(bgr(face), SignKind::kUnknown, colour);
    if (!again) return tl::unexpected(again.error());
    const auto before = r.parsed.value_mph, after = again->parsed.value_mph;
    if (!after && !again->parsed.limit_phrase) continue;  // the crop read less: keep the frame's reading
    // At the frame pass's scale a 75 read "SPEED LIMIT 5" (a shared crop pasted 80 px tall); a single
    // digit that ends the crop's value is that value with its first digit lost.
    if (before && after && *before != *after && !lost_leading_digits(*before, *after)) {
      r.parsed.cls = ReadingClass::kNone;
      r.parsed.reason = "read " + std::to_string(*before) + " in the frame but " + std::to_string(*after) +
                        " at crop resolution";
      r.parsed.value_mph.reset();
      continue;
    }
    const cv::Point2f origin(static_cast<float>(face.x), static_cast<float>(face.y));
    for (auto& line : again->lines)
      for (auto& c : line.box.corners) c += origin;
    again->box = again->box + origin;
    r = std::move(*again);
  }
  return readings;
}

}  // namespace workzone
