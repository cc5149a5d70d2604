#include "workzone/synth/render.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "workzone/synth/random.hpp"

namespace workzone::synth {
namespace {

// Colours are BGR. Device colours follow MUTCD Part 6: fluorescent orange and retro-reflective white, so a
// colour/shape detector tuned on real footage finds them at the same hue.
const cv::Scalar kOrange(0, 100, 255);
const cv::Scalar kOrangeShade(0, 78, 205);
const cv::Scalar kWhite(245, 245, 245);
const cv::Scalar kWhiteShade(200, 200, 205);
const cv::Scalar kBlack(22, 22, 22);
const cv::Scalar kPostGrey(150, 150, 150);
const cv::Scalar kAsphalt(88, 88, 92);
const cv::Scalar kShoulder(110, 110, 114);
const cv::Scalar kLaneWhite(225, 228, 228);
const cv::Scalar kLaneYellow(0, 190, 225);
const cv::Scalar kGrassDark(52, 112, 62);

constexpr int kShift = 3;  // sub-pixel precision of the polygon fills (1/8 px) so far objects do not jitter
constexpr double kSub = 1 << kShift;
constexpr double kFarM = 2000.0;

cv::Point fixed(cv::Point2d p) {
  return {static_cast<int>(std::lround(std::clamp(p.x, -1e6, 1e6) * kSub)),
          static_cast<int>(std::lround(std::clamp(p.y, -1e6, 1e6) * kSub))};
}

void poly(cv::Mat& img, std::initializer_list<cv::Point2d> pts, const cv::Scalar& color) {
  cv::Point buf[8];
  int n = 0;
  for (const auto& p : pts) buf[n++] = fixed(p);
  cv::fillConvexPoly(img, buf, n, color, cv::LINE_8, kShift);
}

/// Axis-aligned rectangle in object-local metres.
void rect(cv::Mat& img, const Billboard& b, double x0, double y0, double x1, double y1, const cv::Scalar& c) {
  poly(img, {b.at(x0, y0), b.at(x1, y0), b.at(x1, y1), b.at(x0, y1)}, c);
}

void disc(cv::Mat& img, const Billboard& b, double x, double y, double r, const cv::Scalar& c) {
  const int radius = std::max(1, static_cast<int>(std::lround(r * b.s * kSub)));
  cv::circle(img, fixed(b.at(x, y)), radius, c, cv::FILLED, cv::LINE_8, kShift);
}

cv::Scalar mix(const cv::Scalar& a, const cv::Scalar& b, double f) { return a * (1.0 - f) + b * f; }

/// Diagonal stripes over a rectangle (barricade rails, vertical panels, chevrons). Drawn into the
/// rectangle's ROI so the stripe polygons are clipped to it for free. Stripes fall toward +x when
/// `down_right`, i.e. toward the side traffic should pass.
void stripes(cv::Mat& img, const Billboard& b, double x0, double y0, double x1, double y1, double stripe_m,
             const cv::Scalar& base, const cv::Scalar& stripe, bool down_right) {
  const cv::Point2d tl = b.at(x0, y1), br = b.at(x1, y0);
  const cv::Rect full(cv::Point(static_cast<int>(std::floor(tl.x)), static_cast<int>(std::floor(tl.y))),
                      cv::Point(static_cast<int>(std::ceil(br.x)), static_cast<int>(std::ceil(br.y))));
  const cv::Rect clipped = full & cv::Rect(0, 0, img.cols, img.rows);
  if (clipped.area() <= 0) return;
  const double period = 2.0 * stripe_m * b.s;
  cv::Mat roi = img(clipped);
  if (period < 3.0) {  // below the pixel grid the stripes average out, as they would on a sensor
    rect(img, b, x0, y0, x1, y1, mix(base, stripe, 0.5));
    return;
  }
  roi.setTo(base);
  const double ox = tl.x - clipped.x, oy = tl.y - clipped.y;
  const double w = br.x - tl.x, h = br.y - tl.y;
  const int k_lo = static_cast<int>(std::floor(-h / period)) - 1;
  const int k_hi = static_cast<int>(std::ceil(w / period)) + 1;
  for (int k = k_lo; k <= k_hi; ++k) {
    const double a = ox + k * period;
    if (a + period + h < -ox && a - h > roi.cols) continue;
    if (down_right) {
      poly(roi, {{a, oy}, {a + period / 2, oy}, {a + period / 2 + h, oy + h}, {a + h, oy + h}}, stripe);
    } else {
      poly(roi, {{a + h, oy}, {a + h + period / 2, oy}, {a + period / 2, oy + h}, {a, oy + h}}, stripe);
    }
  }
}

/// One line of sign text, centred at (x, y) metres, fitted to `height_m` and `max_width_m`.
void sign_text(cv::Mat& img, const Billboard& b, double x, double y, std::string_view line, double height_m,
               double max_width_m, const cv::Scalar& color) {
  const double target_h = height_m * b.s;
  if (target_h < 4.0) {  // unreadable at this size; a dark smudge is what a camera sees
    rect(img, b, x - max_width_m * 0.35, y - height_m * 0.35, x + max_width_m * 0.35, y + height_m * 0.35,
         mix(color, kOrange, 0.5));
    return;
  }
  const int font = cv::FONT_HERSHEY_DUPLEX;
  int base = 0;
  const std::string text(line);
  const cv::Size unit = cv::getTextSize(text, font, 1.0, 1, &base);
  double scale = target_h / unit.height;
  if (unit.width * scale > max_width_m * b.s) scale = max_width_m * b.s / unit.width;
  const int thickness = std::max(1, static_cast<int>(std::lround(scale * 2.2)));
  const cv::Size sz = cv::getTextSize(text, font, scale, thickness, &base);
  const cv::Point2d c = b.at(x, y);
  cv::putText(img, text,
              cv::Point(static_cast<int>(c.x - sz.width / 2.0), static_cast<int>(c.y + sz.height / 2.0)),
              font, scale, color, thickness, cv::LINE_AA);
}

std::vector<std::string_view> lines_of(std::string_view text) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = text.find('\n', start);
    out.push_back(text.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return out;
}

// 5x7 dot-matrix glyphs (rows top to bottom, bit 4 = leftmost column) for LED signs and message boards.
struct Glyph {
  char c;
  std::uint8_t rows[7];
};
constexpr Glyph kGlyphs[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}}, {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
    {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}}, {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
    {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}}, {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}}, {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
    {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}}, {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}}, {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
};

const std::uint8_t* glyph_rows(char c) {
  for (const auto& g : kGlyphs)
    if (g.c == c) return g.rows;
  return nullptr;  // space and unknown characters stay dark
}

/// Deterministic per-(object, frame) hash in [0, 1): flicker and banding must be a pure function of t.
double frame_hash(const SceneObject& o, double t, std::uint32_t salt) {
  std::uint32_t h = o.variant * 2654435761U ^ static_cast<std::uint32_t>(std::llround(t * 1000.0)) * 40503U ^
                    salt * 2246822519U;
  h ^= h >> 15;
  h *= 2246822519U;
  h ^= h >> 13;
  return static_cast<double>(h % 100000U) / 100000.0;
}

/// One line of dot-matrix text centred at (x, y) metres with dot pitch `pitch` metres. `row_on(r)` says
/// whether glyph row r (0..6) is lit in this frame (PWM flicker/rolling shutter leave rows dark).
template <typename RowOn>
void led_text(cv::Mat& img, const Billboard& b, double x, double y, std::string_view line, double pitch,
              const cv::Scalar& lit, const cv::Scalar& unlit, RowOn row_on) {
  const double cell = 6.0 * pitch;
  const double width = cell * static_cast<double>(line.size()) - pitch;
  const double r = std::max(0.38 * pitch, 0.5 / std::max(b.s, 1e-6));
  const bool tiny = pitch * b.s < 1.2;  // dots merge into strokes below ~1 px pitch
  for (std::size_t i = 0; i < line.size(); ++i) {
    const std::uint8_t* rows = glyph_rows(line[i]);
    const double x0 = x - width / 2.0 + cell * static_cast<double>(i);
    for (int row = 0; row < 7; ++row) {
      const double yy = y + 3.0 * pitch - row * pitch;
      const bool on_row = row_on(row);
      for (int col = 0; col < 5; ++col) {
        const bool on = rows && (rows[row] >> (4 - col) & 1U) && on_row;
        if (!on && tiny) continue;
        const cv::Scalar& c = on ? lit : unlit;
        if (tiny)
          rect(img, b, x0 + col * pitch - pitch / 2, yy - pitch / 2, x0 + col * pitch + pitch / 2,
               yy + pitch / 2, c);
        else
          disc(img, b, x0 + col * pitch, yy, r, c);
      }
    }
  }
}

struct DrawContext {
  const Camera& camera;
  double camera_z;
  double t;
};

// ---- one draw function per kind; a new kind adds one here and one case in draw_function() ----

void draw_cone(cv::Mat& img, const DrawContext&, const Billboard& b, const SceneObject&) {
  rect(img, b, -0.19, 0.0, 0.19, 0.04, kBlack);
  const auto hw = [](double y) { return 0.15 - 0.12 * (y - 0.04) / 0.67; };
  // Bands at the MUTCD positions of a 28" cone; the right 30% is in shade to read as a cone, not a triangle.
  const double breaks[] = {0.04, 0.36, 0.45, 0.50, 0.64, 0.71};
  for (int i = 0; i < 5; ++i) {
    const double y0 = breaks[i], y1 = breaks[i + 1];
    const bool white = i == 1 || i == 3;
    poly(img, {b.at(-hw(y0), y0), b.at(hw(y0), y0), b.at(hw(y1), y1), b.at(-hw(y1), y1)},
         white ? kWhite : kOrange);
    poly(img, {b.at(hw(y0) * 0.4, y0), b.at(hw(y0), y0), b.at(hw(y1), y1), b.at(hw(y1) * 0.4, y1)},
         white ? kWhiteShade : kOrangeShade);
  }
}

void draw_drum(cv::Mat& img, const DrawContext&, const Billboard& b, const SceneObject&) {
  rect(img, b, -0.36, 0.0, 0.36, 0.08, kBlack);
  const double band = (0.95 - 0.08) / 5.0;
  for (int i = 0; i < 5; ++i) {
    const double y0 = 0.08 + i * band, y1 = y0 + band;
    const bool white = i % 2 == 1;
    rect(img, b, -0.29, y0, 0.29, y1, white ? kWhite : kOrange);
    // Cylinder shading: darker at both silhouette edges, more on the side away from the sun.
    rect(img, b, 0.14, y0, 0.29, y1, white ? kWhiteShade : kOrangeShade);
    rect(img, b, -0.29, y0, -0.24, y1, white ? kWhiteShade : kOrangeShade);
  }
  rect(img, b, -0.27, 0.93, 0.27, 0.97, kOrangeShade);
}

void draw_barricade(cv::Mat& img, const DrawContext&, const Billboard& b, const SceneObject&) {
  for (double leg : {-0.95, 0.95}) {
    rect(img, b, leg - 0.3, 0.0, leg + 0.3, 0.05, kBlack);
    rect(img, b, leg - 0.04, 0.0, leg + 0.04, 1.45, kWhiteShade);
  }
  for (double y : {0.35, 0.80, 1.25}) stripes(img, b, -1.2, y, 1.2, y + 0.22, 0.15, kWhite, kOrange, true);
}

void draw_vertical_panel(cv::Mat& img, const DrawContext&, const Billboard& b, const SceneObject&) {
  rect(img, b, -0.2, 0.0, 0.2, 0.08, kBlack);
  rect(img, b, -0.025, 0.08, 0.025, 0.5, kPostGrey);
  stripes(img, b, -0.15, 0.5, 0.15, 1.15, 0.1, kWhite, kOrange, true);
}

void draw_warning_sign(cv::Mat& img, const DrawContext&, const Billboard& b, const SceneObject& o) {
  const double r = o.height / 2.0, cy = o.elevation + r;
  rect(img, b, -0.04, 0.0, 0.04, cy, kPostGrey);
  poly(img, {b.at(0, cy + r), b.at(r, cy), b.at(0, cy - r), b.at(-r, cy)}, kBlack);
  const double ri = r * 0.93;
  poly(img, {b.at(0, cy + ri), b.at(ri, cy), b.at(0, cy - ri), b.at(-ri, cy)}, kOrange);
  const auto lines = lines_of(o.text);
  const double line_h = lines.size() > 2 ? 0.13 : 0.16, gap = line_h * 0.45;
  const double total =
      static_cast<double>(lines.size()) * line_h + static_cast<double>(lines.size() - 1) * gap;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const double y = cy + total / 2.0 - line_h / 2.0 - static_cast<double>(i) * (line_h + gap);
    const double half_width = (ri - std::abs(y - cy) - line_h / 2.0) * 0.92;
    sign_text(img, b, 0.0, y, lines[i], line_h, 2.0 * std::max(half_width, 0.1), kBlack);
  }
}

void draw_end_sign(cv::Mat& img, const DrawContext&, const Billboard& b, const SceneObject& o) {
  const double hw = o.width / 2.0, y0 = o.elevation, y1 = o.elevation + o.height;
  for (double post : {-hw * 0.6, hw * 0.6}) rect(img, b, post - 0.04, 0.0, post + 0.04, y0 + 0.1, kPostGrey);
  rect(img, b, -hw, y0, hw, y1, kBlack);
  rect(img, b, -hw + 0.04, y0 + 0.04, hw - 0.04, y1 - 0.04, kOrange);
  const auto lines = lines_of(o.text);
  const double line_h = 0.17, gap = 0.08;
  const double total =
      static_cast<double>(lines.size()) * line_h + static_cast<double>(lines.size() - 1) * gap;
  const double cy = (y0 + y1) / 2.0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const double y = cy + total / 2.0 - line_h / 2.0 - static_cast<double>(i) * (line_h + gap);
    sign_text(img, b, 0.0, y, lines[i], line_h, o.width * 0.85, kBlack);
  }
}

void draw_arrow_board(cv::Mat& img, const DrawContext& ctx, const Billboard& b, const SceneObject& o) {
  const cv::Scalar trailer(70, 70, 75);
  rect(img, b, -0.75, 0.0, -0.5, 0.4, kBlack);
  rect(img, b, 0.5, 0.0, 0.75, 0.4, kBlack);
  rect(img, b, -0.9, 0.35, 0.9, 0.85, trailer);
  rect(img, b, -0.06, 0.85, 0.06, o.elevation, trailer);
  const double y0 = o.elevation, y1 = o.elevation + o.height, cy = (y0 + y1) / 2.0;
  rect(img, b, -1.2, y0, 1.2, y1, cv::Scalar(40, 40, 40));
  rect(img, b, -1.13, y0 + 0.07, 1.13, y1 - 0.07, kBlack);
  // Flashing at ~1 Hz, 55% on, as MUTCD arrow panels do (25-40 flashes per minute is the legal band;
  // faster here so short clips show both phases).
  const bool on = std::fmod(ctx.t + (o.z * 0.013), 1.0) < 0.55;
  const cv::Scalar lamp = on ? cv::Scalar(90, 210, 255) : cv::Scalar(25, 45, 70);
  const double r = 0.065;
  for (double x = -0.95; x <= 0.56; x += 0.25) disc(img, b, x, cy, r, lamp);
  const double head[][2] = {{0.95, 0.0}, {0.75, 0.18}, {0.75, -0.18}, {0.55, 0.36}, {0.55, -0.36}};
  for (const auto& h : head) disc(img, b, h[0], cy + h[1], r, lamp);
}

void draw_work_vehicle(cv::Mat& img, const DrawContext& ctx, const Billboard& b, const SceneObject& o) {
  const cv::Scalar body = (o.variant & 1U) ? cv::Scalar(0, 205, 250) : cv::Scalar(232, 232, 232);
  rect(img, b, -1.12, 0.0, -0.6, 0.55, kBlack);
  rect(img, b, 0.6, 0.0, 1.12, 0.55, kBlack);
  rect(img, b, -1.15, 0.45, 1.15, 0.72, cv::Scalar(50, 50, 50));
  rect(img, b, -1.15, 0.72, 1.15, 2.45, body);
  rect(img, b, -0.015, 1.3, 0.015, 2.4, mix(body, kBlack, 0.5));
  stripes(img, b, -1.1, 0.76, 1.1, 1.22, 0.15, kWhite, kOrange, true);
  rect(img, b, -1.1, 1.3, -0.9, 1.5, cv::Scalar(30, 30, 200));
  rect(img, b, 0.9, 1.3, 1.1, 1.5, cv::Scalar(30, 30, 200));
  // Amber light bar, halves alternating at 2 Hz.
  const bool left_on = std::fmod(ctx.t * 2.0, 1.0) < 0.5;
  const cv::Scalar bright(0, 170, 255), dim(0, 70, 120);
  rect(img, b, -0.7, 2.45, 0.7, 2.5, cv::Scalar(40, 40, 40));
  rect(img, b, -0.65, 2.5, 0.0, 2.66, left_on ? bright : dim);
  rect(img, b, 0.0, 2.5, 0.65, 2.66, left_on ? dim : bright);
}

void draw_worker(cv::Mat& img, const DrawContext&, const Billboard& b, const SceneObject& o) {
  const cv::Scalar vest = (o.variant & 1U) ? cv::Scalar(0, 255, 200) : cv::Scalar(0, 120, 255);
  const cv::Scalar pants(90, 55, 35), shirt(130, 130, 120), skin(120, 160, 205), silver(205, 205, 205);
  const cv::Scalar hat = (o.variant & 2U) ? kWhite : kOrange;
  rect(img, b, -0.17, 0.0, -0.03, 0.85, pants);
  rect(img, b, 0.03, 0.0, 0.17, 0.85, pants);
  rect(img, b, -0.19, 0.0, -0.02, 0.08, kBlack);
  rect(img, b, 0.02, 0.0, 0.19, 0.08, kBlack);
  rect(img, b, -0.29, 0.88, -0.2, 1.42, shirt);
  rect(img, b, 0.2, 0.88, 0.29, 1.42, shirt);
  disc(img, b, -0.245, 0.86, 0.045, skin);
  disc(img, b, 0.245, 0.86, 0.045, skin);
  rect(img, b, -0.21, 0.85, 0.21, 1.45, vest);
  rect(img, b, -0.21, 1.0, 0.21, 1.05, silver);
  rect(img, b, -0.21, 1.2, 0.21, 1.25, silver);
  rect(img, b, -0.04, 1.45, 0.04, 1.5, skin);
  disc(img, b, 0.0, 1.58, 0.1, skin);
  poly(img, {b.at(-0.12, 1.63), b.at(0.12, 1.63), b.at(0.08, 1.75), b.at(-0.08, 1.75)}, hat);
  rect(img, b, -0.14, 1.62, 0.14, 1.65, hat);
}

void draw_car(cv::Mat& img, const DrawContext&, const Billboard& b, const SceneObject& o) {
  static const cv::Scalar kPaint[] = {
      {40, 40, 170}, {140, 80, 40}, {175, 175, 178}, {45, 45, 48}, {228, 228, 228}};
  const cv::Scalar paint = kPaint[o.variant % 5];
  rect(img, b, -0.95, -0.03, 0.95, 0.08, cv::Scalar(35, 35, 38));
  rect(img, b, -0.85, 0.0, -0.6, 0.4, kBlack);
  rect(img, b, 0.6, 0.0, 0.85, 0.4, kBlack);
  rect(img, b, -0.9, 0.25, 0.9, 0.9, paint);
  rect(img, b, -0.9, 0.25, 0.9, 0.38, cv::Scalar(45, 45, 45));
  poly(img, {b.at(-0.82, 0.9), b.at(0.82, 0.9), b.at(0.66, 1.43), b.at(-0.66, 1.43)}, paint);
  poly(img, {b.at(-0.72, 0.95), b.at(0.72, 0.95), b.at(0.6, 1.36), b.at(-0.6, 1.36)}, cv::Scalar(70, 55, 45));
  rect(img, b, -0.88, 0.68, -0.6, 0.82, cv::Scalar(30, 30, 190));
  rect(img, b, 0.6, 0.68, 0.88, 0.82, cv::Scalar(30, 30, 190));
  rect(img, b, -0.16, 0.42, 0.16, 0.54, cv::Scalar(220, 225, 225));
}

void draw_building(cv::Mat& img, const DrawContext& ctx, const Billboard& b, const SceneObject& o) {
  static const cv::Scalar kWalls[] = {{150, 165, 185}, {120, 130, 150}, {180, 180, 175}, {95, 110, 140}};
  const cv::Scalar wall = kWalls[o.variant % 4];
  const Camera& cam = ctx.camera;
  // The wall facing the road is seen in perspective; project its corners directly.
  const double inner = o.x > 0 ? o.x - o.width / 2 : o.x + o.width / 2;
  const double d0 = std::max(o.z - ctx.camera_z, cam.near_m), d1 = o.z + o.depth - ctx.camera_z;
  if (d1 > d0) {
    const auto p = [&](double y, double d) {
      return cv::Point2d(cam.cx + cam.focal_px * inner / d, cam.cy + cam.focal_px * (cam.height_m - y) / d);
    };
    poly(img, {p(0, d0), p(o.height, d0), p(o.height, d1), p(0, d1)}, mix(wall, kBlack, 0.3));
  }
  if (o.z - ctx.camera_z < cam.near_m) return;
  const double hw = o.width / 2;
  rect(img, b, -hw, 0.0, hw, o.height, wall);
  rect(img, b, -hw, o.height - 0.3, hw, o.height, mix(wall, kBlack, 0.5));
  if (b.s * 1.2 < 2.0) return;  // windows below two pixels only add aliasing
  const cv::Scalar glass(95, 75, 60);
  for (double y = 1.2; y + 1.4 < o.height - 0.4; y += 3.0) {
    for (double x = -hw + 1.0; x + 1.2 < hw - 0.5; x += 2.5) rect(img, b, x, y, x + 1.2, y + 1.4, glass);
  }
}

void draw_pole(cv::Mat& img, const DrawContext&, const Billboard& b, const SceneObject& o) {
  const cv::Scalar wood(45, 75, 105);
  poly(img, {b.at(-0.15, 0), b.at(0.15, 0), b.at(0.1, o.height), b.at(-0.1, o.height)}, wood);
  rect(img, b, -1.1, o.height - 0.8, 1.1, o.height - 0.65, wood);
  for (double x : {-0.9, 0.9}) rect(img, b, x - 0.04, o.height - 0.65, x + 0.04, o.height - 0.5, kWhiteShade);
}

void draw_tree(cv::Mat& img, const DrawContext&, const Billboard& b, const SceneObject& o) {
  static const cv::Scalar kLeaves[] = {{40, 95, 45}, {35, 85, 50}, {50, 115, 65}, {45, 105, 80}};
  const cv::Scalar leaves = kLeaves[o.variant % 4];
  rect(img, b, -0.12, 0.0, 0.12, o.height * 0.45, cv::Scalar(40, 60, 85));
  const cv::Point2d c = b.at(0, o.height * 0.62);
  const cv::Size axes(std::max(1, static_cast<int>(o.width / 2 * b.s * kSub)),
                      std::max(1, static_cast<int>(o.height * 0.38 * b.s * kSub)));
  cv::ellipse(img, fixed(c), axes, 0, 0, 360, mix(leaves, kBlack, 0.25), cv::FILLED, cv::LINE_8, kShift);
  const cv::Size inner(axes.width * 4 / 5, axes.height * 4 / 5);
  cv::ellipse(img, fixed(b.at(-o.width * 0.08, o.height * 0.67)), inner, 0, 0, 360, leaves, cv::FILLED,
              cv::LINE_8, kShift);
}

const cv::Scalar kSignYellow(0, 215, 250);
const cv::Scalar kLedAmber(60, 190, 255);
const cv::Scalar kLedOff(18, 22, 28);

void sign_lines(cv::Mat& img, const Billboard& b, double y0, double y1,
                const std::vector<std::string_view>& lines, const std::vector<double>& weights, double width,
                const cv::Scalar& colour) {
  // Lines share the face by weight (the R2-1 numeral is about twice the legend height).
  double total = 0;
  for (double w : weights) total += w;
  double top = y1;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const double h = (y1 - y0) * weights[i] / total;
    sign_text(img, b, 0.0, top - h / 2.0, lines[i], h * 0.72, width, colour);
    top -= h;
  }
}

void draw_speed_limit_sign(cv::Mat& img, const DrawContext&, const Billboard& b, const SceneObject& o) {
  const double hw = o.width / 2.0, y0 = o.elevation, y1 = o.elevation + o.height;
  rect(img, b, -0.05, 0.0, 0.05, y0 + 0.2, kPostGrey);
  if (o.variant & 1U) {  // G20-5aP WORK ZONE plaque (orange) above
    rect(img, b, -hw, y1 + 0.05, hw, y1 + 0.55, kBlack);
    rect(img, b, -hw + 0.03, y1 + 0.08, hw - 0.03, y1 + 0.52, kOrange);
    sign_lines(img, b, y1 + 0.1, y1 + 0.5, {"WORK", "ZONE"}, {1, 1}, o.width * 0.8, kBlack);
  }
  if (o.variant & 2U) {  // R2-6P FINES DOUBLE plaque (white) below
    rect(img, b, -hw, y0 - 0.55, hw, y0 - 0.05, kBlack);
    rect(img, b, -hw + 0.03, y0 - 0.52, hw - 0.03, y0 - 0.08, kWhite);
    sign_lines(img, b, y0 - 0.5, y0 - 0.1, {"FINES", "DOUBLE"}, {1, 1}, o.width * 0.8, kBlack);
  }
  rect(img, b, -hw, y0, hw, y1, kBlack);
  rect(img, b, -hw + 0.025, y0 + 0.025, hw - 0.025, y1 - 0.025, kWhite);
  rect(img, b, -hw + 0.04, y0 + 0.04, hw - 0.04, y1 - 0.04, kBlack);
  rect(img, b, -hw + 0.055, y0 + 0.055, hw - 0.055, y1 - 0.055, kWhite);
  const auto lines = lines_of(o.text);
  sign_lines(img, b, y0 + 0.08, y1 - 0.1, lines, {1.0, 1.0, 2.3}, o.width * 0.8, kBlack);
}

void draw_advisory_plaque(cv::Mat& img, const DrawContext&, const Billboard& b, const SceneObject& o) {
  const double hw = o.width / 2.0, y0 = o.elevation, y1 = o.elevation + o.height;
  rect(img, b, -0.04, 0.0, 0.04, y1 + 0.9, kPostGrey);
  // The warning diamond above (a curve symbol): a W13-1P is always mounted under a warning sign.
  const double d = 0.61, cy = y1 + 0.12 + d;
  poly(img, {b.at(0, cy + d), b.at(d, cy), b.at(0, cy - d), b.at(-d, cy)}, kBlack);
  poly(img, {b.at(0, cy + d - 0.05), b.at(d - 0.05, cy), b.at(0, cy - d + 0.05), b.at(-d + 0.05, cy)},
       kSignYellow);
  rect(img, b, -0.05, cy - 0.3, 0.05, cy + 0.1, kBlack);
  poly(img, {b.at(-0.05, cy + 0.1), b.at(0.05, cy + 0.1), b.at(0.25, cy + 0.25), b.at(0.15, cy + 0.3)},
       kBlack);
  poly(img, {b.at(0.12, cy + 0.38), b.at(0.32, cy + 0.36), b.at(0.26, cy + 0.18)}, kBlack);
  rect(img, b, -hw, y0, hw, y1, kBlack);
  rect(img, b, -hw + 0.03, y0 + 0.03, hw - 0.03, y1 - 0.03, kSignYellow);
  sign_lines(img, b, y0 + 0.06, y1 - 0.06, lines_of(o.text), {1.4, 1.0}, o.width * 0.82, kBlack);
}

void draw_digital_speed_sign(cv::Mat& img, const DrawContext& ctx, const Billboard& b, const SceneObject& o) {
  const double hw = o.width / 2.0, y0 = o.elevation, y1 = o.elevation + o.height;
  rect(img, b, -0.05, 0.0, 0.05, y0, kPostGrey);
  rect(img, b, -0.5, 0.0, 0.5, 0.5, cv::Scalar(60, 60, 64));  // trailer
  rect(img, b, -hw, y0, hw, y1, kBlack);
  rect(img, b, -hw + 0.04, y0 + 0.04, hw - 0.04, y1 - 0.04, kWhite);
  const double split = y0 + o.height * 0.52;
  sign_lines(img, b, split + 0.04, y1 - 0.06, {"SPEED", "LIMIT"}, {1, 1}, o.width * 0.82, kBlack);
  rect(img, b, -hw + 0.07, y0 + 0.07, hw - 0.07, split, kBlack);
  // PWM flicker: in about a third of the frames the camera's exposure misses the lit phase of some rows.
  const double f = frame_hash(o, ctx.t, 1);
  const int dark_from = static_cast<int>(frame_hash(o, ctx.t, 2) * 7.0);
  const int dark_rows = f < 0.35 ? 2 + static_cast<int>(frame_hash(o, ctx.t, 3) * 3.0) : 0;
  const cv::Scalar lit = (o.variant & 4U) ? cv::Scalar(235, 235, 235) : kLedAmber;
  const double pitch = (split - y0 - 0.14) / 8.0;
  led_text(img, b, 0.0, (y0 + 0.07 + split) / 2.0, o.text, pitch, lit, kLedOff,
           [&](int row) { return row < dark_from || row >= dark_from + dark_rows; });
}

void draw_message_board(cv::Mat& img, const DrawContext& ctx, const Billboard& b, const SceneObject& o) {
  const double hw = o.width / 2.0, y0 = o.elevation, y1 = o.elevation + o.height;
  const cv::Scalar trailer(70, 70, 75);
  rect(img, b, -1.0, 0.0, -0.75, 0.4, kBlack);
  rect(img, b, 0.75, 0.0, 1.0, 0.4, kBlack);
  rect(img, b, -1.1, 0.35, 1.1, 0.85, trailer);
  rect(img, b, -0.08, 0.85, 0.08, y0, trailer);
  rect(img, b, -hw, y0, hw, y1, cv::Scalar(40, 40, 40));
  rect(img, b, -hw + 0.06, y0 + 0.06, hw - 0.06, y1 - 0.06, kBlack);
  const bool second = board_shows_second_phase(o, ctx.t);
  const auto lines = lines_of(second ? o.text_b : o.text);
  const double pitch = 0.066;  // 7 rows = 0.46 m: the MUTCD minimum 18" character height
  // Rolling shutter: in half the frames a band of glyph rows is caught in the LEDs' off phase; the band
  // drifts down the board from frame to frame.
  const bool banded = frame_hash(o, ctx.t, 4) < 0.5;
  const double band = std::fmod(ctx.t * 3.7, 1.0);
  const double line_h = 9.0 * pitch;
  const double top = (y0 + y1) / 2.0 + line_h * static_cast<double>(lines.size()) / 2.0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const double cy = top - line_h * (static_cast<double>(i) + 0.5);
    led_text(img, b, 0.0, cy, lines[i], pitch, kLedAmber, kLedOff, [&](int row) {
      if (!banded) return true;
      // Row position over the whole board in [0, 1), top to bottom.
      const double pos =
          (static_cast<double>(i) * 9.0 + 1.0 + row) / (9.0 * static_cast<double>(lines.size()));
      return std::abs(pos - band) > 0.12;
    });
  }
}

using DrawFn = void (*)(cv::Mat&, const DrawContext&, const Billboard&, const SceneObject&);

DrawFn draw_function(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kCone:
      return draw_cone;
    case ObjectKind::kDrum:
      return draw_drum;
    case ObjectKind::kBarricade:
      return draw_barricade;
    case ObjectKind::kVerticalPanel:
      return draw_vertical_panel;
    case ObjectKind::kWarningSign:
      return draw_warning_sign;
    case ObjectKind::kEndSign:
      return draw_end_sign;
    case ObjectKind::kArrowBoard:
      return draw_arrow_board;
    case ObjectKind::kWorkVehicle:
      return draw_work_vehicle;
    case ObjectKind::kWorker:
      return draw_worker;
    case ObjectKind::kCar:
      return draw_car;
    case ObjectKind::kBuilding:
      return draw_building;
    case ObjectKind::kPole:
      return draw_pole;
    case ObjectKind::kTree:
      return draw_tree;
    case ObjectKind::kSpeedLimitSign:
      return draw_speed_limit_sign;
    case ObjectKind::kAdvisoryPlaque:
      return draw_advisory_plaque;
    case ObjectKind::kDigitalSpeedSign:
      return draw_digital_speed_sign;
    case ObjectKind::kMessageBoard:
      return draw_message_board;
  }
  return draw_cone;
}

cv::Mat make_background(const Camera& cam, std::uint32_t seed) {
  cv::Mat bg(cam.height, cam.width, CV_8UC3);
  const int horizon = static_cast<int>(std::lround(cam.cy));
  const cv::Scalar zenith(215, 165, 110), haze(238, 225, 210), ground_far(120, 150, 130),
      ground_near(58, 125, 70);
  for (int y = 0; y < cam.height; ++y) {
    cv::Scalar c;
    if (y < horizon) {
      c = mix(zenith, haze, std::pow(static_cast<double>(y) / std::max(1, horizon), 1.5));
    } else {
      // Aerial perspective: the ground fades toward the haze colour near the horizon.
      const double f = std::min(1.0, static_cast<double>(y - horizon) / (0.25 * cam.height));
      c = mix(ground_far, ground_near, std::sqrt(f));
    }
    bg.row(y).setTo(c);
  }
  // A distant tree line/hills at infinity: it does not move while driving straight, which is correct.
  Random rng = Random::stream(seed, 4);
  std::vector<cv::Point> hills;
  hills.emplace_back(0, horizon + 1);
  double h = rng.uniform(4.0, 14.0);
  for (int x = 0; x <= cam.width; x += 8) {
    h = std::clamp(h + rng.uniform(-2.5, 2.5), 2.0, 0.06 * cam.height);
    hills.emplace_back(x, horizon - static_cast<int>(h * cam.height / 540.0));
  }
  hills.emplace_back(cam.width, horizon + 1);
  cv::fillPoly(bg, std::vector<std::vector<cv::Point>>{hills}, cv::Scalar(95, 120, 100));
  return bg;
}

}  // namespace

Camera Camera::for_size(int width, int height) {
  Camera c;
  c.width = width;
  c.height = height;
  c.focal_px = 0.85 * width;
  c.cx = width / 2.0;
  c.cy = 0.42 * height;
  return c;
}

std::optional<Billboard> billboard(const Camera& cam, const SceneObject& o, double camera_z, double t) {
  double d = o.z_at(t) - camera_z;
  if (o.kind == ObjectKind::kBuilding && d < cam.near_m && d + o.depth > cam.near_m) d = cam.near_m;
  if (d < cam.near_m || d > kFarM) return std::nullopt;
  Billboard b;
  b.depth = d;
  b.s = cam.focal_px / d;
  b.u0 = cam.cx + b.s * o.x;
  b.v0 = cam.cy + b.s * cam.height_m;
  return b;
}

std::optional<cv::Rect2d> label_box(const Camera& cam, const SceneObject& o, double camera_z, double t) {
  const auto b = billboard(cam, o, camera_z, t);
  if (!b) return std::nullopt;
  const cv::Point2d tl = b->at(-o.width / 2, o.elevation + o.height), br = b->at(o.width / 2, o.elevation);
  return cv::Rect2d(tl, br);
}

Renderer::Renderer(const Scenario& scenario, const Camera& camera, const RenderConfig& config)
    : scenario_(scenario), camera_(camera), config_(config) {
  background_ = make_background(camera_, scenario.config.seed);
  if (config_.noise_std > 0.0) {
    // A few pre-drawn noise fields cycled per frame: per-frame randn on a full frame would cost more than
    // the whole scene, and a 4-frame cycle is invisible in motion.
    cv::RNG rng(scenario.config.seed * 2654435761U + 7U);
    for (int i = 0; i < 4; ++i) {
      cv::Mat n(camera_.height, camera_.width, CV_16SC3);
      rng.fill(n, cv::RNG::NORMAL, 0.0, config_.noise_std);
      cv::Mat plus, minus;
      n.convertTo(plus, CV_8UC3);  // saturates negatives to 0
      cv::Mat neg = -n;
      neg.convertTo(minus, CV_8UC3);
      noise_plus_.push_back(plus);
      noise_minus_.push_back(minus);
    }
  }
}

void Renderer::degrade(double t, cv::Mat& img) const {
  const RenderConfig& c = config_;
  if (c.blur_sigma > 0.0) cv::GaussianBlur(img, img, cv::Size(), c.blur_sigma);
  if (c.night > 0.0) {
    // Gamma 1 + 1.6 * night: the road and sky go dark, while white signs (lit by headlights) and LEDs stay
    // readable, as at night.
    cv::Mat lut(1, 256, CV_8U);
    for (int i = 0; i < 256; ++i)
      lut.at<uchar>(i) =
          cv::saturate_cast<uchar>(255.0 * std::pow(i / 255.0, 1.0 + 1.6 * c.night) * (1.0 - 0.35 * c.night));
    cv::LUT(img, lut, img);
  }
  if (c.glare > 0.0) {
    cv::Mat veil(img.size(), CV_8UC3);
    const cv::Point2d sun(0.85 * img.cols, 0.05 * img.rows);
    const double r0 = 0.6 * img.cols;
    for (int y = 0; y < img.rows; ++y) {
      auto* p = veil.ptr<cv::Vec3b>(y);
      for (int x = 0; x < img.cols; ++x) {
        const double d = std::hypot(x - sun.x, y - sun.y) / r0;
        const auto v = cv::saturate_cast<uchar>(c.glare * (40.0 + 170.0 * std::exp(-d * d * 2.5)));
        p[x] = cv::Vec3b(v, v, v);
      }
    }
    cv::add(img, veil, img);
  }
  if (c.rain > 0.0) {
    img.convertTo(img, -1, 1.0 - 0.15 * c.rain, 20.0 * c.rain);
    // Streaks re-drawn every frame from a time-seeded stream: rain does not follow the scene.
    Random rng =
        Random::stream(scenario_.config.seed ^ static_cast<std::uint32_t>(std::llround(t * 1000.0)), 7);
    const int n = static_cast<int>(c.rain * 0.0015 * img.cols * img.rows / 10.0);
    cv::Mat layer = cv::Mat::zeros(img.size(), img.type());
    for (int i = 0; i < n; ++i) {
      const cv::Point2d p(rng.uniform(0.0, img.cols), rng.uniform(0.0, img.rows));
      const double len = rng.uniform(0.02, 0.06) * img.rows;
      cv::line(layer, p, p + cv::Point2d(0.25 * len, len), cv::Scalar(70, 70, 70), 1, cv::LINE_AA);
    }
    cv::add(img, layer, img);
  }
}

void Renderer::draw_ground(cv::Mat& img, double camera_z) const {
  const Camera& c = camera_;
  const auto quad = [&](double x0, double x1, double z0, double z1, const cv::Scalar& color) {
    const double d0 = std::max(z0 - camera_z, 1.0), d1 = std::min(z1 - camera_z, kFarM);
    if (d1 <= d0) return;
    const auto p = [&](double x, double d) {
      return cv::Point2d(c.cx + c.focal_px * x / d, c.cy + c.focal_px * c.height_m / d);
    };
    poly(img, {p(x0, d0), p(x1, d0), p(x1, d1), p(x0, d1)}, color);
  };
  const double near = camera_z, far = camera_z + kFarM;
  // Mowing stripes and road patches are fixed in the world, so they stream toward the camera.
  for (double z = std::floor(near / 16.0) * 16.0; z < near + 160.0; z += 16.0) {
    quad(-80.0, -6.4, z, z + 8.0, kGrassDark);
    quad(4.3, 80.0, z, z + 8.0, kGrassDark);
  }
  quad(-6.4, -5.4, near, far, kShoulder);
  quad(1.8, 4.3, near, far, kShoulder);
  quad(-5.4, 1.8, near, far, kAsphalt);
  for (double z = std::floor(near / 37.0) * 37.0; z < near + 250.0; z += 37.0) {
    const auto k = static_cast<std::uint32_t>(std::lround(z / 37.0));
    const double x = -4.5 + static_cast<double>((k * 2654435761U) % 600U) / 100.0;
    quad(x, x + 1.2, z, z + 2.5, cv::Scalar(72, 72, 76));
  }
  quad(-5.4, -5.25, near, far, kLaneYellow);
  quad(1.65, 1.8, near, far, kLaneWhite);
  for (double z = std::floor(near / 12.0) * 12.0; z < near + 400.0; z += 12.0) {
    quad(-1.875, -1.725, z, z + 3.0, kLaneWhite);
  }
}

void Renderer::render(double t, cv::Mat& out) {
  const double camera_z = scenario_.config.speed_mps * t;
  background_.copyTo(out);
  draw_ground(out, camera_z);
  order_.clear();
  for (std::size_t i = 0; i < scenario_.objects.size(); ++i) {
    const SceneObject& o = scenario_.objects[i];
    const auto b = billboard(camera_, o, camera_z, t);
    if (!b) continue;
    if (b->s * std::max(o.width, o.height) < 1.0) continue;  // sub-pixel: nothing to draw
    order_.emplace_back(b->depth, i);
  }
  // Painter's algorithm, far to near; ties keep scenario order so frames are deterministic.
  std::stable_sort(order_.begin(), order_.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  const DrawContext ctx{camera_, camera_z, t};
  for (const auto& [depth, i] : order_) {
    const SceneObject& o = scenario_.objects[i];
    const auto b = billboard(camera_, o, camera_z, t);
    draw_function(o.kind)(out, ctx, *b, o);
  }
  if (config_.blur) cv::GaussianBlur(out, out, cv::Size(3, 3), 0.8);
  degrade(t, out);
  if (!noise_plus_.empty()) {
    // Indexed by time, not by call count, so a frame is the same however the caller seeks.
    const auto k = static_cast<std::size_t>(std::llround(t * 1000.0)) % noise_plus_.size();
    cv::add(out, noise_plus_[k], out);
    cv::subtract(out, noise_minus_[k], out);
  }
  if (config_.jpeg_quality > 0) {
    std::vector<uchar> buf;
    cv::imencode(".jpg", out, buf, {cv::IMWRITE_JPEG_QUALITY, config_.jpeg_quality});
    out = cv::imdecode(buf, cv::IMREAD_COLOR);
  }
}

}  // namespace workzone::synth
