#include "workzone/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace workzone::eval {
namespace {

using Opt = std::optional<double>;

Opt ratio(double num, double den) { return den == 0.0 ? Opt{} : Opt{num / den}; }

Opt f1_of(Opt p, Opt r) {
  if (!p || !r || *p + *r <= 0.0) return std::nullopt;
  return 2.0 * *p * *r / (*p + *r);
}

Opt per_fps(Opt frames, Opt fps) {
  if (!frames || !fps || *fps == 0.0) return std::nullopt;
  return *frames / *fps;
}

std::int64_t last_end(const StateIntervals& states) {
  std::int64_t last = -1;
  for (const auto& [name, list] : states) {
    for (const auto& iv : list) last = std::max(last, iv.end);
  }
  return last;
}

const std::vector<Interval>& intervals_of(const StateIntervals& states, const char* name) {
  static const std::vector<Interval> kEmpty;
  const auto it = states.find(name);
  return it == states.end() ? kEmpty : it->second;
}

std::int64_t overlap(const Interval& a, const Interval& b) {
  return std::min(a.end, b.end) - std::max(a.start, b.start) + 1;
}

/// Maximal runs of frames where `pred(label)` holds.
template <typename Pred>
std::vector<Interval> runs(const std::vector<std::uint8_t>& labels, Pred pred) {
  std::vector<Interval> out;
  std::int64_t start = -1;
  const auto n = static_cast<std::int64_t>(labels.size());
  for (std::int64_t i = 0; i < n; ++i) {
    const bool on = pred(labels[static_cast<std::size_t>(i)]);
    if (on && start < 0) start = i;
    if (!on && start >= 0) {
      out.push_back(Interval{start, i - 1});
      start = -1;
    }
  }
  if (start >= 0) out.push_back(Interval{start, n - 1});
  return out;
}

struct Transition {
  std::uint8_t from;
  std::uint8_t to;
  std::int64_t frame;
};

std::vector<Transition> transitions_of(const std::vector<std::uint8_t>& labels) {
  std::vector<Transition> out;
  for (std::size_t i = 1; i < labels.size(); ++i) {
    if (labels[i] != labels[i - 1])
      out.push_back(Transition{labels[i - 1], labels[i], static_cast<std::int64_t>(i)});
  }
  return out;
}

// Greedy, in GT order: the first unused prediction of the same kind within the tolerance.
std::int64_t match_transitions(const std::vector<Transition>& gt, const std::vector<Transition>& pred,
                               int tol) {
  std::vector<bool> used(pred.size(), false);
  std::int64_t matched = 0;
  for (const auto& g : gt) {
    for (std::size_t j = 0; j < pred.size(); ++j) {
      const auto& p = pred[j];
      if (used[j] || p.from != g.from || p.to != g.to || std::llabs(p.frame - g.frame) > tol) continue;
      used[j] = true;
      ++matched;
      break;
    }
  }
  return matched;
}

// Greedy one-to-one, in GT order: the first unused prediction overlapping by at least `min_overlap`.
std::int64_t match_events(const std::vector<Interval>& gt, const std::vector<Interval>& pred,
                          int min_overlap) {
  std::vector<bool> used(pred.size(), false);
  std::int64_t matched = 0;
  for (const auto& g : gt) {
    for (std::size_t j = 0; j < pred.size(); ++j) {
      if (used[j] || overlap(g, pred[j]) < min_overlap) continue;
      used[j] = true;
      ++matched;
      break;
    }
  }
  return matched;
}

// The paper's definition: an event counts when it overlaps any event of the other side (many-to-one).
std::int64_t count_overlapping(const std::vector<Interval>& xs, const std::vector<Interval>& ys,
                               int min_overlap) {
  std::int64_t n = 0;
  for (const auto& x : xs) {
    if (std::any_of(ys.begin(), ys.end(), [&](const Interval& y) { return overlap(x, y) >= min_overlap; }))
      ++n;
  }
  return n;
}

Opt min_start(const std::vector<Interval>& list) {
  if (list.empty()) return std::nullopt;
  std::int64_t m = list.front().start;
  for (const auto& iv : list) m = std::min(m, iv.start);
  return static_cast<double>(m);
}

Opt matched_start(const std::vector<Interval>& gt, const std::vector<Interval>& pred) {
  for (const auto& g : gt) {
    for (const auto& p : pred) {
      if (overlap(g, p) >= 1) return static_cast<double>(p.start);
    }
  }
  return std::nullopt;
}

Opt first_frame(const std::vector<std::uint8_t>& labels, bool (*pred)(std::uint8_t)) {
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (pred(labels[i])) return static_cast<double>(i);
  }
  return std::nullopt;
}

bool not_outside(std::uint8_t l) { return l != kOut; }

Opt sub(Opt a, Opt b) { return a && b ? Opt{*a - *b} : Opt{}; }
Opt abs_of(Opt a) { return a ? Opt{std::fabs(*a)} : Opt{}; }

std::int64_t rising_edges(const std::vector<bool>& mask) {
  std::int64_t n = 0;
  bool prev = false;
  for (const bool m : mask) {
    if (m && !prev) ++n;
    prev = m;
  }
  return n;
}

}  // namespace

std::vector<std::uint8_t> paint_labels(const StateIntervals& states, std::int64_t total_frames) {
  std::vector<std::uint8_t> labels(static_cast<std::size_t>(std::max<std::int64_t>(total_frames, 0)), kOut);
  for (const std::uint8_t code : {kIn, kExit, kApp, kOut}) {
    for (const auto& iv : intervals_of(states, kStateNames[code])) {
      const std::int64_t a = std::max<std::int64_t>(iv.start, 0);
      const std::int64_t b = std::min<std::int64_t>(iv.end, total_frames - 1);
      for (std::int64_t f = a; f <= b; ++f) labels[static_cast<std::size_t>(f)] = code;
    }
  }
  return labels;
}

MetricMap evaluate_video(const StateIntervals& gt_states, const VideoPrediction& pred,
                         const EvalOptions& options) {
  MetricMap m;
  const Opt fps = pred.fps && *pred.fps > 0.0 ? pred.fps : Opt{};
  const std::int64_t total = std::max(last_end(gt_states), last_end(pred.states)) + 1;
  const std::vector<std::uint8_t> g = paint_labels(gt_states, total);
  const std::vector<std::uint8_t> p = paint_labels(pred.states, total);
  const auto n = static_cast<double>(total);

  m["total_frames"] = n;
  m["fps_estimate"] = fps;

  // Frame level.
  std::int64_t correct = 0;
  for (std::size_t i = 0; i < g.size(); ++i) correct += g[i] == p[i] ? 1 : 0;
  m["frame_accuracy"] = ratio(static_cast<double>(correct), n);
  m["time_in_error_frames"] = n - static_cast<double>(correct);
  m["time_in_error_sec"] = per_fps(m["time_in_error_frames"], fps);

  // Transitions.
  const auto gt_tr = transitions_of(g);
  const auto pred_tr = transitions_of(p);
  const auto ng = static_cast<double>(gt_tr.size());
  const auto np = static_cast<double>(pred_tr.size());
  auto transition_metrics = [&](int tol, const std::string& suffix) {
    const auto matched = static_cast<double>(match_transitions(gt_tr, pred_tr, tol));
    m["transition_recall" + suffix] = ratio(matched, ng);
    m["transition_precision" + suffix] = ratio(matched, np);
    m["transition_accuracy" + suffix] = (ng == 0.0 && np == 0.0) ? 1.0 : matched / std::max(ng, np);
    return matched;
  };
  m["transition_matched"] = transition_metrics(options.transition_tolerance_frames, "");
  for (const int tol : options.tolerance_table) transition_metrics(tol, "_tol" + std::to_string(tol));
  m["transition_gt_count"] = ng;
  m["transition_pred_count"] = np;

  // INSIDE events on the interval lists as given; advisory events on runs of non-outside labels.
  const auto& gt_in = intervals_of(gt_states, "inside");
  const auto& pred_in = intervals_of(pred.states, "inside");
  const int k = options.min_event_overlap_frames;
  const auto ev_matched = static_cast<double>(match_events(gt_in, pred_in, k));
  m["event_recall"] = ratio(ev_matched, static_cast<double>(gt_in.size()));
  m["event_precision"] = ratio(ev_matched, static_cast<double>(pred_in.size()));
  m["event_f1"] = f1_of(m["event_precision"], m["event_recall"]);
  m["event_overlap_precision"] =
      ratio(static_cast<double>(count_overlapping(pred_in, gt_in, k)), static_cast<double>(pred_in.size()));
  m["event_overlap_recall"] =
      ratio(static_cast<double>(count_overlapping(gt_in, pred_in, k)), static_cast<double>(gt_in.size()));
  m["event_overlap_f1"] = f1_of(m["event_overlap_precision"], m["event_overlap_recall"]);
  m["gt_event_count"] = static_cast<double>(gt_in.size());
  m["pred_event_count"] = static_cast<double>(pred_in.size());

  const auto gt_adv = runs(g, not_outside);
  const auto pred_adv = runs(p, not_outside);
  const auto adv_matched = static_cast<double>(match_events(gt_adv, pred_adv, k));
  m["advisory_event_recall"] = ratio(adv_matched, static_cast<double>(gt_adv.size()));
  m["advisory_event_precision"] = ratio(adv_matched, static_cast<double>(pred_adv.size()));
  m["advisory_event_f1"] = f1_of(m["advisory_event_precision"], m["advisory_event_recall"]);

  // Entry and start frames.
  for (const char* state : {"inside", "approaching"}) {
    const std::string s = state;
    const Opt gs = min_start(intervals_of(gt_states, state));
    const Opt ps = min_start(intervals_of(pred.states, state));
    m["gt_" + s + "_start_frame"] = gs;
    m["pred_" + s + "_start_frame"] = ps;
    m["pred_minus_gt_" + s + "_start_frames"] = sub(ps, gs);
    m["pred_" + s + "_start_matched_frame"] =
        matched_start(intervals_of(gt_states, state), intervals_of(pred.states, state));
  }
  m["entry_timing_mae_frames"] = abs_of(m["pred_minus_gt_inside_start_frames"]);
  m["entry_timing_mae_sec"] = per_fps(m["entry_timing_mae_frames"], fps);

  // False activations: prediction active where GT says outside.
  std::vector<bool> false_active(g.size());
  double gt_outside = 0;
  double false_frames = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    false_active[i] = g[i] == kOut && p[i] != kOut;
    gt_outside += g[i] == kOut ? 1 : 0;
    false_frames += false_active[i] ? 1 : 0;
  }
  m["false_activation_rate"] = gt_outside == 0 ? 0.0 : false_frames / gt_outside;
  m["false_advisory_rate"] = m["false_activation_rate"];
  const auto fa_count = static_cast<double>(rising_edges(false_active));
  m["false_activation_count"] = fa_count;
  // Plain doubles: GCC 12 misreports optional<double> arithmetic here as maybe-uninitialized.
  const double minutes = fps ? n / *fps / 60.0 : 0.0;
  const Opt fa_per_min = minutes > 0 ? Opt{fa_count / minutes} : Opt{};
  m["false_activations_per_minute"] = fa_per_min;
  m["false_positives_per_minute"] = fa_per_min;
  m["false_advisories_per_minute"] = fa_per_min;
  m["false_activations_per_hour"] = fa_per_min ? Opt{*fa_per_min * 60.0} : Opt{};

  // Event-style false activations: predicted advisory runs that touch no GT advisory run. The reference's
  // onset count above also counts a prediction that merely outlasts the GT zone or starts early.
  const auto fa_events =
      static_cast<double>(pred_adv.size()) - static_cast<double>(count_overlapping(pred_adv, gt_adv, 1));
  m["false_activation_events"] = fa_events;
  m["false_activation_events_per_hour"] = minutes > 0 ? Opt{fa_events / minutes * 60.0} : Opt{};

  // Flicker: every change of the predicted state counts, per minute of video.
  m["pred_state_changes"] = np;
  m["flicker_per_min"] = minutes > 0 ? Opt{np / minutes} : Opt{};

  double persistence = 0;
  for (const auto& r : pred_adv) persistence += static_cast<double>(r.end - r.start + 1);
  m["mean_activation_persistence_frames"] =
      pred_adv.empty() ? 0.0 : persistence / static_cast<double>(pred_adv.size());
  m["mean_activation_persistence_sec"] = per_fps(m["mean_activation_persistence_frames"], fps);

  // Advisory timing.
  const Opt gt_adv_start = first_frame(g, not_outside);
  const Opt pred_adv_start = first_frame(p, not_outside);
  m["advisory_start_error_frames"] = sub(pred_adv_start, gt_adv_start);
  m["advisory_start_error_sec"] = per_fps(m["advisory_start_error_frames"], fps);
  m["advisory_timing_mae_frames"] = abs_of(m["advisory_start_error_frames"]);
  m["advisory_timing_mae_sec"] = per_fps(m["advisory_timing_mae_frames"], fps);
  m["lead_time_sec"] = per_fps(sub(min_start(gt_in), pred_adv_start), fps);

  double gt_adv_frames = 0;
  double covered = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    gt_adv_frames += g[i] != kOut ? 1 : 0;
    covered += (g[i] != kOut && p[i] != kOut) ? 1 : 0;
  }
  if (gt_adv_start && pred_adv_start && gt_adv_frames > 0) {
    m["late_advisory_rate"] = std::min(1.0, std::max(0.0, *pred_adv_start - *gt_adv_start) / gt_adv_frames);
  } else {
    m["late_advisory_rate"] = std::nullopt;
  }
  m["advisory_coverage_ratio"] = ratio(covered, gt_adv_frames);
  m["simulated_speed_violation_reduction"] =
      m["advisory_coverage_ratio"] ? Opt{*m["advisory_coverage_ratio"] * 0.4} : Opt{};

  // Per-state IoU and macro P/R/F1.
  double iou_sum = 0;
  int iou_n = 0;
  double ps_sum = 0, rs_sum = 0, fs_sum = 0;
  int ps_n = 0, rs_n = 0, fs_n = 0;
  for (std::uint8_t s = 0; s < 4; ++s) {
    double tp = 0, fp = 0, fn = 0;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const bool gs = g[i] == s;
      const bool pss = p[i] == s;
      tp += (gs && pss) ? 1 : 0;
      fp += (!gs && pss) ? 1 : 0;
      fn += (gs && !pss) ? 1 : 0;
    }
    const Opt iou = ratio(tp, tp + fp + fn);
    m[std::string("iou_") + kStateNames[s]] = iou;
    if (iou) {
      iou_sum += *iou;
      ++iou_n;
    }
    const Opt prec = ratio(tp, tp + fp);
    const Opt rec = ratio(tp, tp + fn);
    const Opt f1 = f1_of(prec, rec);
    if (prec) ps_sum += *prec, ++ps_n;
    if (rec) rs_sum += *rec, ++rs_n;
    if (f1) fs_sum += *f1, ++fs_n;
  }
  m["mean_iou"] = iou_n > 0 ? Opt{iou_sum / iou_n} : Opt{};
  m["macro_precision"] = ps_n > 0 ? Opt{ps_sum / ps_n} : Opt{};
  m["macro_recall"] = rs_n > 0 ? Opt{rs_sum / rs_n} : Opt{};
  m["macro_f1"] = fs_n > 0 ? Opt{fs_sum / fs_n} : Opt{};
  return m;
}

MetricMap summarise(const std::vector<const MetricMap*>& per_video) {
  std::map<std::string, std::vector<double>> values;
  for (const MetricMap* mm : per_video) {
    for (const auto& [name, v] : *mm) {
      auto& list = values[name];
      if (v) list.push_back(*v);
    }
  }
  MetricMap out;
  for (auto& [name, list] : values) {
    const auto cnt = static_cast<double>(list.size());
    out[name + "_n"] = cnt;
    if (list.empty()) {
      out[name + "_mean"] = std::nullopt;
      out[name + "_std"] = std::nullopt;
      out[name + "_median"] = std::nullopt;
      continue;
    }
    double sum = 0;
    for (const double v : list) sum += v;
    const double mean = sum / cnt;
    double sq = 0;
    for (const double v : list) sq += (v - mean) * (v - mean);
    out[name + "_mean"] = mean;
    out[name + "_std"] = std::sqrt(sq / cnt);
    std::sort(list.begin(), list.end());
    const std::size_t k = list.size();
    out[name + "_median"] = k % 2 == 1 ? list[k / 2] : 0.5 * (list[k / 2 - 1] + list[k / 2]);
  }
  return out;
}

EvalReport evaluate(const GroundTruth& gt, const Predictions& preds, const EvalOptions& options) {
  EvalReport report;
  std::vector<const MetricMap*> valid;
  report.videos.reserve(gt.size());
  for (const auto& [video, states] : gt) {
    VideoResult r;
    r.video = video;
    if (last_end(states) < 0) {
      r.error = "empty_ground_truth";
    } else if (const auto it = preds.find(video); it == preds.end()) {
      r.error = "missing predictions or states";
    } else {
      r.metrics = evaluate_video(states, it->second, options);
    }
    report.videos.push_back(std::move(r));
  }
  for (const auto& r : report.videos) {
    if (!r.error) valid.push_back(&r.metrics);
  }
  report.summary = summarise(valid);
  report.summary["videos_evaluated"] = static_cast<double>(valid.size());
  report.summary["videos_total"] = static_cast<double>(gt.size());
  return report;
}

void accumulate_counts(const StateIntervals& gt, const StateIntervals& pred, double fps,
                       int min_event_overlap_frames, PooledCounts& counts) {
  const std::int64_t total = std::max(last_end(gt), last_end(pred)) + 1;
  const auto g = paint_labels(gt, total);
  const auto p = paint_labels(pred, total);
  const auto& gt_in = intervals_of(gt, "inside");
  const auto& pred_in = intervals_of(pred, "inside");
  counts.pred_events += static_cast<double>(pred_in.size());
  counts.gt_events += static_cast<double>(gt_in.size());
  counts.pred_events_hit += static_cast<double>(count_overlapping(pred_in, gt_in, min_event_overlap_frames));
  counts.gt_events_hit += static_cast<double>(count_overlapping(gt_in, pred_in, min_event_overlap_frames));
  const auto gt_adv = runs(g, not_outside);
  const auto pred_adv = runs(p, not_outside);
  counts.false_activation_events +=
      static_cast<double>(pred_adv.size()) - static_cast<double>(count_overlapping(pred_adv, gt_adv, 1));
  bool prev = false;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const bool fa = g[i] == kOut && p[i] != kOut;
    counts.false_activations += (fa && !prev) ? 1 : 0;
    prev = fa;
    if (i > 0) {
      counts.pred_changes += p[i] != p[i - 1] ? 1 : 0;
      counts.gt_changes += g[i] != g[i - 1] ? 1 : 0;
    }
  }
  if (fps > 0) counts.seconds += static_cast<double>(total) / fps;
}

PooledMetrics pooled_metrics(const PooledCounts& c) {
  PooledMetrics m;
  m.event_precision = ratio(c.pred_events_hit, c.pred_events);
  m.event_recall = ratio(c.gt_events_hit, c.gt_events);
  m.event_f1 = f1_of(m.event_precision, m.event_recall);
  // A system that never predicts INSIDE on clips with work zones has F1 0, not "undefined".
  if (!m.event_f1 && c.gt_events > 0) m.event_f1 = 0.0;
  if (c.seconds > 0) {
    m.false_activations_per_hour = c.false_activation_events / (c.seconds / 3600.0);
    m.false_activation_onsets_per_hour = c.false_activations / (c.seconds / 3600.0);
    m.flicker_per_min = c.pred_changes / (c.seconds / 60.0);
    m.gt_flicker_per_min = c.gt_changes / (c.seconds / 60.0);
  }
  return m;
}

}  // namespace workzone::eval
