#include "workzone/detect/cue_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "workzone/core/types.hpp"

namespace workzone {
namespace {

// 0 below lo, 1 above hi, linear in between.
double ramp(double x, double lo, double hi) {
  if (x <= lo) return 0.0;
  if (x >= hi) return 1.0;
  return (x - lo) / (hi - lo);
}

// Trapezoid: 0 outside [a, d], 1 on [b, c].
double window(double x, double a, double b, double c, double d) {
  return std::min(ramp(x, a, b), 1.0 - ramp(x, c, d));
}

// Track families: a candidate may change class between frames (a far drum looks like a cone), so
// persistence is counted per family, not per class.
enum Family : int { kChannel = 0, kSign, kWorker, kEquipment, kBoard, kRegulatory };

struct Candidate {
  const char* cls = "";
  Family family = kChannel;
  cv::Rect box;  // processing resolution
  double base = 0.0;
  bool coasted = false;
};

struct Track {
  cv::Rect box;
  Family family = kChannel;
  const char* cls = "";
  double score = 0.0;
  int age = 0;
  int missed = 0;
};

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(static_cast<std::size_t>(n)) {
    std::iota(parent.begin(), parent.end(), 0);
  }
  int find(int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

struct Blob {
  int label = 0;
  cv::Rect box;
  int area = 0;
};

std::vector<Blob> blobs_of(const cv::Mat& mask, cv::Mat& labels, int min_area, std::size_t max_blobs) {
  cv::Mat stats;
  cv::Mat centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<Blob> blobs;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area) continue;
    blobs.push_back({i,
                     {stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                      stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT)},
                     area});
  }
  if (blobs.size() > max_blobs) {
    // Keeps the largest: a frame full of specks (foliage, gravel) must not blow the time budget.
    std::partial_sort(blobs.begin(), blobs.begin() + static_cast<std::ptrdiff_t>(max_blobs), blobs.end(),
                      [](const Blob& a, const Blob& b) { return a.area > b.area; });
    blobs.resize(max_blobs);
  }
  return blobs;
}

double fraction(const cv::Mat& mask, const cv::Rect& r) {
  const cv::Rect c = r & cv::Rect(0, 0, mask.cols, mask.rows);
  if (c.area() <= 0) return 0.0;
  return static_cast<double>(cv::countNonZero(mask(c))) / c.area();
}

// Shape statistics of one merged orange group, from the pixels of its member labels only.
struct GroupShape {
  double fill = 0;          // orange pixels / bbox area
  double mean_s = 0;        // mean saturation of the orange pixels
  double mean_h = 0;        // mean hue with the red end unwrapped (H 178 -> -2)
  double taper = 1;         // mean row extent of the top third / bottom third
  double widest_pos = 0.5;  // row of the widest extent, as a fraction of the height
  double top_narrow = 1;    // extent of the top 15% rows / widest extent
  double bottom_narrow = 1;
};

GroupShape shape_of(const cv::Mat& labels, const cv::Mat& hue, const cv::Mat& sat, const cv::Rect& box,
                    const std::vector<int>& group_of, int group) {
  GroupShape s;
  std::vector<int> extent(static_cast<std::size_t>(box.height), 0);
  long count = 0;
  long sum_s = 0;
  long sum_h = 0;
  for (int y = 0; y < box.height; ++y) {
    const int* lr = labels.ptr<int>(box.y + y) + box.x;
    const std::uint8_t* hr = hue.ptr<std::uint8_t>(box.y + y) + box.x;
    const std::uint8_t* sr = sat.ptr<std::uint8_t>(box.y + y) + box.x;
    int lo = -1;
    int hi = -1;
    for (int x = 0; x < box.width; ++x) {
      const int l = lr[x];
      if (l > 0 && group_of[static_cast<std::size_t>(l)] == group) {
        if (lo < 0) lo = x;
        hi = x;
        ++count;
        sum_s += sr[x];
        sum_h += hr[x] >= 90 ? hr[x] - 180 : hr[x];
      }
    }
    extent[static_cast<std::size_t>(y)] = lo < 0 ? 0 : hi - lo + 1;
  }
  s.fill = static_cast<double>(count) / std::max(1, box.area());
  s.mean_s = count > 0 ? static_cast<double>(sum_s) / static_cast<double>(count) : 0.0;
  s.mean_h = count > 0 ? static_cast<double>(sum_h) / static_cast<double>(count) : 0.0;
  auto mean_nonzero = [&](int y0, int y1) {
    double sum = 0;
    int n = 0;
    for (int y = y0; y < y1; ++y)
      if (extent[static_cast<std::size_t>(y)] > 0) {
        sum += extent[static_cast<std::size_t>(y)];
        ++n;
      }
    return n > 0 ? sum / n : 0.0;
  };
  const int third = std::max(1, box.height / 3);
  const double top = mean_nonzero(0, third);
  const double bottom = mean_nonzero(box.height - third, box.height);
  s.taper = bottom > 0 ? top / bottom : 1.0;
  const auto widest = std::max_element(extent.begin(), extent.end());
  const double wmax = std::max(1, *widest);
  s.widest_pos = (static_cast<double>(widest - extent.begin()) + 0.5) / box.height;
  const int edge = std::max(1, static_cast<int>(std::lround(box.height * 0.15)));
  s.top_narrow = mean_nonzero(0, edge) / wmax;
  s.bottom_narrow = mean_nonzero(box.height - edge, box.height) / wmax;
  return s;
}

}  // namespace

Status validate(const CueDetectorConfig& c) {
  auto pair = [](int lo, int hi, const char* name) -> Status {
    if (lo > hi)
      return fail(std::string("cue detector: ") + name + "_h_lo must not exceed " + name + "_h_hi");
    return {};
  };
  if (c.orange_h_hi >= c.orange_red_h_lo)
    return fail("cue detector: orange_h_hi must be below orange_red_h_lo");
  if (auto s = pair(c.lime_h_lo, c.lime_h_hi, "lime"); !s) return s;
  if (auto s = pair(c.yellow_h_lo, c.yellow_h_hi, "yellow"); !s) return s;
  return {};
}

struct CueDetector::Impl {
  CueDetectorConfig cfg;
  std::vector<Track> tracks;
  bool night = false;
  double mean_v = 0;
  cv::Ptr<cv::CLAHE> clahe;
  // Buffers reused across frames so steady state allocates nothing.
  cv::Mat small, hsv, ch[3], orange, white, pale, lime, yellow, amber, dark, labels, tmp;

  explicit Impl(CueDetectorConfig c) : cfg(std::move(c)) {
    clahe = cv::createCLAHE(cfg.clahe_clip_limit, cv::Size(cfg.clahe_tile, cfg.clahe_tile));
  }

  void orange_candidates(std::vector<Candidate>& out) const;
  void lime_candidates(std::vector<Candidate>& out) const;
  void yellow_candidates(std::vector<Candidate>& out) const;
  void board_candidates(std::vector<Candidate>& out) const;
  void regulatory_candidates(std::vector<Candidate>& out) const;
  std::vector<double> persistence(const std::vector<Candidate>& candidates);
  std::vector<Track> coasting;  // tracks missed this frame but still reported

  mutable cv::Mat labels2;
};

void CueDetector::Impl::orange_candidates(std::vector<Candidate>& out) const {
  const int W = orange.cols;
  const int H = orange.rows;
  const double yh = cfg.horizon_frac * H;
  cv::Mat& lab = labels2;
  std::vector<Blob> blobs = blobs_of(orange, lab, 3, 250);
  const int n = static_cast<int>(blobs.size());
  if (n == 0) return;

  // Drums, panels and barricades are orange bands separated by white retro-reflective bands: merge blobs
  // that overlap across a mostly white gap, so the device is analysed whole and its bands counted.
  UnionFind uf(n);
  std::vector<int> hmerges(static_cast<std::size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    const cv::Rect& a = blobs[i].box;
    for (int j = i + 1; j < n; ++j) {
      const cv::Rect& b = blobs[j].box;
      const int x_ov = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
      const int y_ov = std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y);
      if (x_ov >= 0.5 * std::min(a.width, b.width) && y_ov <= 0) {
        const int gap = -y_ov;
        if (gap > std::max(3.0, 1.3 * std::max(a.height, b.height))) continue;
        const int x0 = std::max(a.x, b.x);
        const int y0 = std::min(a.y + a.height, b.y + b.height);
        if (gap == 0 || fraction(pale, cv::Rect(x0, y0, x_ov, gap)) >= 0.3) uf.unite(i, j);
      } else if (y_ov >= 0.5 * std::min(a.height, b.height) && x_ov <= 0) {
        const int gap = -x_ov;
        if (gap > std::max(2.0, 1.2 * std::max(a.width, b.width))) continue;
        const int x0 = std::min(a.x + a.width, b.x + b.width);
        const int y0 = std::max(a.y, b.y);
        // Side by side, only a white gap counts: sunlit asphalt is pale too and would join two red cars.
        if (gap == 0 || fraction(night ? pale : white, cv::Rect(x0, y0, gap, y_ov)) >= 0.3) {
          uf.unite(i, j);
          ++hmerges[static_cast<std::size_t>(i)];
        }
      }
    }
  }
  const int max_label = lab.rows > 0 ? *std::max_element(lab.begin<int>(), lab.end<int>()) : 0;
  std::vector<int> group_of(static_cast<std::size_t>(max_label) + 1, -1);
  struct Group {
    cv::Rect box;
    int bands = 0;
    int hmerges = 0;
    int area = 0;
  };
  std::vector<Group> groups(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int r = uf.find(i);
    group_of[static_cast<std::size_t>(blobs[i].label)] = r;
    Group& g = groups[static_cast<std::size_t>(r)];
    g.box = g.bands == 0 ? blobs[i].box : (g.box | blobs[i].box);
    ++g.bands;
    g.hmerges += hmerges[static_cast<std::size_t>(i)];
    g.area += blobs[i].area;
  }

  const int s_min = night ? cfg.night_s_min : cfg.orange_s_min;
  for (int gi = 0; gi < n; ++gi) {
    const Group& g = groups[static_cast<std::size_t>(gi)];
    if (g.bands == 0 || g.area < 6) continue;
    const cv::Rect& b = g.box;
    const double h = b.height;
    const double w = b.width;
    if (h > 0.6 * H || w > 0.5 * W) continue;  // facades, orange buses: far larger than any device
    const GroupShape s = shape_of(lab, ch[0], ch[1], b, group_of, gi);
    const double white_frac = fraction(pale, b);
    // Red-shifted blobs are usually shaded cones but also red cars and tail lights: partial credit only.
    const double q_col = (0.6 + 0.4 * ramp(s.mean_s, s_min, s_min + 40)) *
                         (0.7 + 0.3 * window(s.mean_h, -9.0, -3.0, 16.0, 20.0));
    const double q_size = ramp(h, 2.5, 12.0);
    const double bottom = b.y + h;
    const double d = bottom - yh;
    const double r = h / std::max(d, 0.03 * H);
    const bool grounded = d > -0.03 * H;
    const double a = h / w;
    const bool striped = g.bands >= 2 || white_frac >= 0.15;

    double best = 0;
    const char* cls = "";
    Family fam = kChannel;
    auto consider = [&](double q, const char* c, Family f) {
      if (q > best) {
        best = q;
        cls = c;
        fam = f;
      }
    };
    if (grounded) {
      // Measured on the clips: cones give r = 0.1-0.4 (18-28 in cones, camera ~1.5 m, horizon uncertain).
      const double q_row = window(r, 0.04, 0.08, 1.2, 2.2);
      // Below ~8 px the taper of a cone is not resolved.
      const double taper_weight = 0.7 * ramp(h, 6.0, 12.0);
      // Cone: a tapered single body (its white collar may split it in two), taller than wide.
      consider(window(a, 0.8, 1.2, 3.2, 4.5) * (1.0 - taper_weight * ramp(s.taper, 0.65, 0.95)) *
                   window(s.fill, 0.2, 0.35, 0.85, 0.97) * q_row,
               "Cone", kChannel);
      // Drum: two or more bands of about equal width, with white between them. Drums and barricades are
      // not considered for red-shifted groups: a red car's body and trunk around a pale rear window (or two
      // red cars side by side) form the same banded pattern, and shaded devices are rarely that red.
      if (g.bands >= 2 && s.mean_h >= 2.0)
        consider(window(a, 0.7, 1.0, 2.2, 2.8) * ramp(s.taper, 0.55, 0.8) *
                     window(white_frac, 0.05, 0.12, 0.6, 0.8) * window(r, 0.06, 0.12, 1.6, 2.4),
                 "Drum", kChannel);
      // Vertical panel: tall and narrow with diagonal stripes.
      if (striped)
        consider(window(a, 1.8, 2.4, 6.0, 9.0) * window(s.taper, 0.4, 0.6, 1.6, 2.2) * q_row,
                 "Vertical Panel", kChannel);
      // Tubular marker: a thin post, usually with white collars.
      if (w <= 6)
        consider(window(a, 3.5, 4.5, 12.0, 20.0) * (white_frac >= 0.05 ? 1.0 : 0.6) * q_row, "Tubular Marker",
                 kChannel);
      // Barricade: wide striped rails, raised on legs (so its orange part may end above the ground).
      if ((g.hmerges >= 1 || white_frac >= 0.2) && s.mean_h >= 2.0)
        consider(window(w / h, 1.2, 1.6, 6.0, 10.0) * window(r, 0.04, 0.1, 1.5, 2.5), "Barricade", kChannel);
      // Orange plastic barrier / water-filled wall: wide, solid, no white.
      if (g.bands == 1 && white_frac < 0.2 && s.mean_h >= 4.0)
        consider(0.8 * window(w / h, 1.6, 2.2, 8.0, 12.0) * ramp(s.fill, 0.45, 0.65) * q_row, "Barrier",
                 kChannel);
    }
    // Orange vest: a torso spans the horizon row (camera at chest height) and, unlike a cone, is about as
    // tall as its bottom is below the horizon (r ~ 1.2 on the ground-plane model; cones measure r < 0.5).
    {
      const double top_off = (b.y - yh) / H;
      consider(window(top_off, -0.3, -0.15, 0.05, 0.15) * window(r, 0.6, 0.9, 3.0, 5.0) *
                   window(a, 0.7, 0.9, 2.2, 3.0) * window(s.taper, 0.6, 0.8, 1.3, 1.6) *
                   ramp(s.fill, 0.35, 0.55) * ramp(h, 4.0, 8.0),
               "Worker", kWorker);
    }
    // Orange diamond warning sign: widest at mid height, narrow at top and bottom, with a dark legend.
    if (bottom > 0.1 * H && b.y < 0.8 * H) {
      cv::Rect inner(b.x + b.width / 4, b.y + b.height / 4, std::max(1, b.width / 2),
                     std::max(1, b.height / 2));
      const double dark_in = fraction(dark, inner);
      consider(window(a, 0.65, 0.8, 1.25, 1.5) * window(s.widest_pos, 0.2, 0.35, 0.65, 0.8) *
                   (1.0 - ramp(s.top_narrow, 0.45, 0.75)) * (1.0 - ramp(s.bottom_narrow, 0.45, 0.75)) *
                   window(s.fill, 0.28, 0.38, 0.72, 0.85) * (0.5 + 0.5 * ramp(dark_in, 0.02, 0.10)) *
                   ramp(h, 4.0, 7.0),
               "Temporary Traffic Control Sign", kSign);
    }
    const double base = best * q_col * q_size;
    if (base >= 0.1) out.push_back({cls, fam, b, base});
  }
}

void CueDetector::Impl::lime_candidates(std::vector<Candidate>& out) const {
  const int H = lime.rows;
  const double yh = cfg.horizon_frac * H;
  cv::Mat& lab = labels2;
  const int s_min = night ? cfg.night_s_min : cfg.lime_s_min;
  for (const Blob& blob : blobs_of(lime, lab, 5, 60)) {
    const cv::Rect& b = blob.box;
    const double h = b.height;
    const double w = b.width;
    if (h > 0.35 * H) continue;
    // A standing person's torso spans the horizon row: the camera (~1.4 m) is at chest height.
    const double top_off = (b.y - yh) / H;
    const double q_pos = window(top_off, -0.3, -0.15, 0.2, 0.35);
    const double fill = static_cast<double>(blob.area) / b.area();
    const double sat = cv::mean(ch[1](b), lime(b))[0];
    const double q = window(h / w, 0.4, 0.7, 2.8, 4.0) * window(fill, 0.2, 0.35, 1.0, 1.1) * q_pos *
                     ramp(h, 2.5, 8.0) * (0.6 + 0.4 * ramp(sat, s_min, s_min + 50));
    if (q >= 0.1) out.push_back({"Worker", kWorker, b, q});
  }
}

void CueDetector::Impl::yellow_candidates(std::vector<Candidate>& out) const {
  const int W = yellow.cols;
  const int H = yellow.rows;
  const double yh = cfg.horizon_frac * H;
  cv::Mat& lab = labels2;
  const int min_area = std::max(20, static_cast<int>(0.0015 * W * H));
  for (const Blob& blob : blobs_of(yellow, lab, min_area, 40)) {
    const cv::Rect& b = blob.box;
    const double h = b.height;
    const double w = b.width;
    const double d = b.y + h - yh;
    if (d < 0.02 * H || h > 0.7 * H) continue;
    const double fill = static_cast<double>(blob.area) / b.area();
    // Lane paint is thin and diagonal (low fill); a diamond sign is narrow at top and bottom, not a machine.
    const double q = window(w / h, 0.4, 0.7, 3.0, 5.0) * ramp(fill, 0.25, 0.45) *
                     window(h / std::max(d, 0.03 * H), 0.1, 0.25, 2.5, 4.0) *
                     ramp(std::sqrt(blob.area), 6.0, 16.0);
    if (q >= 0.1) out.push_back({"Work Equipment", kEquipment, b, q});
  }
}

void CueDetector::Impl::board_candidates(std::vector<Candidate>& out) const {
  const int H = amber.rows;
  cv::Mat& lab = labels2;
  for (const Blob& blob : blobs_of(amber, lab, 6, 60)) {
    const cv::Rect& b = blob.box;
    const double h = b.height;
    const double w = b.width;
    if (w < 5 || h < 2 || h > 0.25 * H) continue;
    const double cy = b.y + h / 2;
    if (cy < 0.15 * H || cy > 0.8 * H) continue;
    // The LEDs sit on a black panel: the panel around the lit pixels must be dark.
    const cv::Rect panel(b.x - b.width / 4, b.y - b.height / 3, b.width + b.width / 2,
                         b.height + 2 * (b.height / 3));
    const double dark_frac = fraction(dark, panel);
    const double lit = static_cast<double>(blob.area) / b.area();
    const double q = window(w / h, 1.1, 1.6, 4.5, 7.0) * window(lit, 0.08, 0.15, 0.65, 0.85) *
                     ramp(dark_frac, 0.2, 0.4) * ramp(w, 5.0, 12.0);
    if (q >= 0.1) out.push_back({"Arrow Board", kBoard, b, q});
  }
}

void CueDetector::Impl::regulatory_candidates(std::vector<Candidate>& out) const {
  const int H = white.rows;
  const double yh = cfg.horizon_frac * H;
  cv::Mat& lab = labels2;
  for (const Blob& blob : blobs_of(white, lab, 20, 80)) {
    const cv::Rect& b = blob.box;
    const double h = b.height;
    const double w = b.width;
    if (h < 6 || h > 0.3 * H || w < 4) continue;
    const double cy = b.y + h / 2;
    if (cy < 0.05 * H || cy > yh + 0.1 * H) continue;
    const double fill = static_cast<double>(blob.area) / b.area();
    cv::Rect inner(b.x + b.width / 6, b.y + b.height / 6, std::max(1, 2 * b.width / 3),
                   std::max(1, 2 * b.height / 3));
    const double text = fraction(dark, inner);
    // R2-1 speed limit signs are 24x30 in (aspect 1.25) with black legend filling a good part of the face.
    const double q = window(h / w, 0.95, 1.1, 1.6, 1.9) * window(fill, 0.45, 0.55, 0.92, 0.98) *
                     window(text, 0.03, 0.08, 0.4, 0.55) * ramp(h, 6.0, 14.0);
    if (q >= 0.1) out.push_back({kRegulatorySignClass, kRegulatory, b, q});
  }
}

std::vector<double> CueDetector::Impl::persistence(const std::vector<Candidate>& candidates) {
  std::vector<double> factor(candidates.size(), 0.0);
  coasting.clear();
  std::vector<bool> used(tracks.size(), false);
  std::vector<Track> next;
  next.reserve(candidates.size() + tracks.size());
  const int persist = std::max(1, cfg.persist_frames);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    int best = -1;
    double best_q = 0.0;
    for (std::size_t t = 0; t < tracks.size(); ++t) {
      if (used[t] || tracks[t].family != c.family) continue;
      // Objects grow and drift outward as the car approaches: accept overlap or a near centre.
      const cv::Rect& tb = tracks[t].box;
      const double dx = (tb.x + tb.width / 2.0) - (c.box.x + c.box.width / 2.0);
      const double dy = (tb.y + tb.height / 2.0) - (c.box.y + c.box.height / 2.0);
      const double reach = 0.6 * std::max({c.box.width, c.box.height, tb.width, tb.height}) + 3.0;
      const double dist = std::sqrt(dx * dx + dy * dy);
      const double q = std::max(box_iou(cv::Rect2f(tb), cv::Rect2f(c.box)),
                                dist <= reach ? 0.01 + 0.5 * (1.0 - dist / reach) : 0.0);
      if (q > best_q) {
        best_q = q;
        best = static_cast<int>(t);
      }
    }
    int age = 1;
    if (best >= 0) {
      used[static_cast<std::size_t>(best)] = true;
      age = tracks[static_cast<std::size_t>(best)].age + 1;
    }
    factor[i] = persist <= 1 ? 1.0 : 0.5 + 0.5 * std::min(1.0, (age - 1.0) / (persist - 1.0));
    next.push_back({c.box, c.family, c.cls, c.base * factor[i], age, 0});
  }
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    if (used[t] || tracks[t].missed >= cfg.max_missed) continue;
    Track kept = tracks[t];
    ++kept.missed;
    // Coasting: a device seen for a while and missed for a frame or two (occlusion, motion blur,
    // compression) is still there; report it with a decaying score, as a tracker would.
    kept.score *= 0.8;
    if (kept.age >= persist) coasting.push_back(kept);
    next.push_back(kept);
  }
  tracks = std::move(next);
  return factor;
}

CueDetector::CueDetector(CueDetectorConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
CueDetector::~CueDetector() = default;
CueDetector::CueDetector(CueDetector&&) noexcept = default;
CueDetector& CueDetector::operator=(CueDetector&&) noexcept = default;

Result<std::unique_ptr<CueDetector>> CueDetector::create(const CueDetectorConfig& config) {
  if (auto s = validate(config); !s) return tl::unexpected(s.error());
  return std::make_unique<CueDetector>(config);
}

void CueDetector::reset() { impl_->tracks.clear(); }
bool CueDetector::last_frame_night() const { return impl_->night; }
double CueDetector::last_mean_v() const { return impl_->mean_v; }
const CueDetectorConfig& CueDetector::config() const { return impl_->cfg; }

Result<std::vector<Detection>> CueDetector::detect(const cv::Mat& bgr) {
  if (bgr.empty()) return fail("cue detector: empty frame");
  if (bgr.type() != CV_8UC3) return fail("cue detector: expected an 8-bit 3-channel BGR frame");
  Impl& m = *impl_;
  const CueDetectorConfig& c = m.cfg;
  const int W = std::min(c.process_width, bgr.cols);
  const int H = std::max(1, static_cast<int>(std::lround(static_cast<double>(bgr.rows) * W / bgr.cols)));
  if (W == bgr.cols) {
    m.small = bgr;
  } else {
    cv::resize(bgr, m.small, cv::Size(W, H), 0, 0, cv::INTER_AREA);
  }
  const double sx = static_cast<double>(bgr.cols) / W;
  const double sy = static_cast<double>(bgr.rows) / H;

  cv::cvtColor(m.small, m.hsv, cv::COLOR_BGR2HSV);
  cv::split(m.hsv, m.ch);
  m.mean_v = cv::mean(m.ch[2])[0];
  m.night = m.mean_v < c.night_v_threshold;
  if (m.night) {
    // Fluorescent devices stay saturated in the dark but fall below the day V minima; CLAHE restores
    // local contrast without amplifying the whole frame's noise as a global gain would.
    m.clahe->apply(m.ch[2], m.ch[2]);
    cv::merge(m.ch, 3, m.hsv);
  }
  const int os = m.night ? c.night_s_min : c.orange_s_min;
  const int ov = m.night ? c.night_v_min : c.orange_v_min;
  const int ls = m.night ? c.night_s_min : c.lime_s_min;
  const int lv = m.night ? c.night_v_min : c.lime_v_min;
  cv::inRange(m.hsv, cv::Scalar(0, os, ov), cv::Scalar(c.orange_h_hi, 255, 255), m.orange);
  cv::inRange(m.hsv, cv::Scalar(c.orange_red_h_lo, os, ov), cv::Scalar(179, 255, 255), m.tmp);
  cv::bitwise_or(m.orange, m.tmp, m.orange);
  cv::inRange(m.hsv, cv::Scalar(0, 0, c.white_v_min), cv::Scalar(179, c.white_s_max, 255), m.white);
  // Retro-reflective bands in shade are grey, not white: for band merging only desaturation matters.
  cv::inRange(m.hsv, cv::Scalar(0, 0, m.night ? 45 : 90), cv::Scalar(179, m.night ? 120 : c.white_s_max, 255),
              m.pale);
  cv::inRange(m.hsv, cv::Scalar(c.lime_h_lo, ls, lv), cv::Scalar(c.lime_h_hi, 255, 255), m.lime);
  cv::inRange(m.hsv, cv::Scalar(c.yellow_h_lo, c.yellow_s_min, c.yellow_v_min),
              cv::Scalar(c.yellow_h_hi, 255, 255), m.yellow);
  cv::inRange(m.hsv, cv::Scalar(8, 60, c.amber_v_min), cv::Scalar(35, 255, 255), m.amber);
  cv::threshold(m.ch[2], m.dark, c.panel_v_max, 255, cv::THRESH_BINARY_INV);
  // Machines are made of panels broken by shadows and glass: close small gaps before labelling.
  cv::morphologyEx(m.yellow, m.yellow, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  cv::dilate(m.amber, m.amber, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));

  std::vector<Candidate> candidates;
  m.orange_candidates(candidates);
  m.lime_candidates(candidates);
  m.yellow_candidates(candidates);
  m.board_candidates(candidates);
  if (c.emit_regulatory_signs) m.regulatory_candidates(candidates);

  const std::vector<double> factor = m.persistence(candidates);
  for (const Track& t : m.coasting) candidates.push_back({t.cls, t.family, t.box, t.score, true});
  std::vector<Detection> out;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const double score = std::clamp(candidates[i].base * (i < factor.size() ? factor[i] : 1.0), 0.0, 1.0);
    if (score < c.min_score) continue;
    const cv::Rect& b = candidates[i].box;
    out.push_back({candidates[i].cls, static_cast<float>(score),
                   cv::Rect2f(static_cast<float>(b.x * sx), static_cast<float>(b.y * sy),
                              static_cast<float>(b.width * sx), static_cast<float>(b.height * sy)),
                   candidates[i].coasted});
  }
  return out;
}

}  // namespace workzone
