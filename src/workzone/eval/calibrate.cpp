#include "workzone/eval/calibrate.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <random>
#include <thread>

#include "workzone/detect/perception_io.hpp"
#include "workzone/temporal/cue_score.hpp"
#include "workzone/temporal/fusion.hpp"

namespace workzone::eval {
namespace fs = std::filesystem;

namespace {

const char* state_key(ZoneState s) { return kStateNames[static_cast<int>(s)]; }

// Sample-and-hold of per-row states into intervals, as the timeline reader does for a strided CSV.
StateIntervals to_intervals(const std::vector<std::int64_t>& frames, const std::vector<ZoneState>& states) {
  StateIntervals out;
  if (frames.empty()) return out;
  std::int64_t run_start = 0;
  ZoneState run = states[0];
  for (std::size_t k = 1; k < frames.size(); ++k) {
    if (states[k] == run || frames[k] <= frames[k - 1]) continue;
    out[state_key(run)].push_back(Interval{run_start, frames[k] - 1});
    run = states[k];
    run_start = frames[k];
  }
  out[state_key(run)].push_back(Interval{run_start, std::max(run_start, frames.back())});
  return out;
}

double trace_fps(const std::vector<FramePerception>& frames) {
  std::vector<double> rates;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const double dt = frames[i].time_sec - frames[i - 1].time_sec;
    const auto df = static_cast<double>(frames[i].frame - frames[i - 1].frame);
    if (dt > 0 && df > 0) rates.push_back(df / dt);
  }
  if (rates.empty()) return 30.0;
  std::sort(rates.begin(), rates.end());
  const std::size_t n = rates.size();
  return n % 2 == 1 ? rates[n / 2] : 0.5 * (rates[n / 2 - 1] + rates[n / 2]);
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

bool thresholds_ordered(const StateMachineConfig& c) {
  return c.approach_threshold <= c.exit_threshold && c.exit_threshold < c.entry_threshold;
}

double draw(std::mt19937_64& rng, const double (&range)[2]) {
  return std::uniform_real_distribution<double>(range[0], range[1])(rng);
}

TemporalConfig random_config(const TemporalConfig& base, const SearchSpace& sp, std::mt19937_64& rng) {
  TemporalConfig c = base;
  c.fusion.ema_beta = draw(rng, sp.ema_beta);
  c.fusion.clip_gate = draw(rng, sp.clip_gate);
  c.fusion.yolo_weight = draw(rng, sp.yolo_weight);
  c.state_machine.outside_confirm_s = draw(rng, sp.outside_confirm_s);
  c.state_machine.approach_timeout_s = draw(rng, sp.approach_timeout_s);
  for (int attempt = 0; attempt < 100; ++attempt) {
    c.state_machine.approach_threshold = draw(rng, sp.approach_threshold);
    c.state_machine.entry_threshold = draw(rng, sp.entry_threshold);
    c.state_machine.exit_threshold = draw(rng, sp.exit_threshold);
    if (thresholds_ordered(c.state_machine)) break;
  }
  if (!thresholds_ordered(c.state_machine)) c.state_machine = base.state_machine;
  return c;
}

double nudge(std::mt19937_64& rng, double v, const double (&range)[2], double sigma) {
  const double step = std::normal_distribution<double>(0.0, sigma * (range[1] - range[0]))(rng);
  return std::clamp(v + step, range[0], range[1]);
}

TemporalConfig perturb(const TemporalConfig& c0, const SearchSpace& sp, double sigma, std::mt19937_64& rng) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    TemporalConfig c = c0;
    c.fusion.ema_beta = nudge(rng, c.fusion.ema_beta, sp.ema_beta, sigma);
    c.fusion.clip_gate = nudge(rng, c.fusion.clip_gate, sp.clip_gate, sigma);
    c.fusion.yolo_weight = nudge(rng, c.fusion.yolo_weight, sp.yolo_weight, sigma);
    c.state_machine.outside_confirm_s =
        nudge(rng, c.state_machine.outside_confirm_s, sp.outside_confirm_s, sigma);
    c.state_machine.approach_timeout_s =
        nudge(rng, c.state_machine.approach_timeout_s, sp.approach_timeout_s, sigma);
    c.state_machine.approach_threshold =
        nudge(rng, c.state_machine.approach_threshold, sp.approach_threshold, sigma);
    c.state_machine.entry_threshold = nudge(rng, c.state_machine.entry_threshold, sp.entry_threshold, sigma);
    c.state_machine.exit_threshold = nudge(rng, c.state_machine.exit_threshold, sp.exit_threshold, sigma);
    if (thresholds_ordered(c.state_machine)) return c;
  }
  return c0;
}

// Scores configurations on `threads` threads; each thread owns its TemporalCore instances.
std::vector<Score> score_batch(const std::vector<TemporalConfig>& configs,
                               const std::vector<ReplayClip>& clips, const std::vector<std::size_t>& subset,
                               const Objective& objective, int threads) {
  std::vector<Score> scores(configs.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < configs.size(); i = next++)
      scores[i] = score_config(configs[i], clips, subset, objective);
  };
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(configs.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return scores;
}

}  // namespace

Result<std::vector<ReplayClip>> load_replay_dataset(const std::string& gt_path,
                                                    const std::string& traces_dir) {
  auto gt = read_ground_truth(gt_path);
  if (!gt) return tl::unexpected(gt.error());
  std::error_code ec;
  if (!fs::is_directory(traces_dir, ec))
    return fail(traces_dir + ": not a directory of <video stem>.jsonl traces");
  std::vector<ReplayClip> clips;
  for (const auto& [video, states] : *gt) {
    bool any = false;
    for (const auto& [s, l] : states) any = any || !l.empty();
    if (!any) continue;
    const fs::path trace = fs::path(traces_dir) / (fs::path(video).stem().string() + ".jsonl");
    if (!fs::exists(trace)) continue;
    auto frames = read_perception_file(trace.string());
    if (!frames) return tl::unexpected(frames.error());
    if (frames->empty()) return fail(trace.string() + ": empty perception trace");
    ReplayClip clip;
    clip.video = video;
    clip.gt = states;
    clip.fps = trace_fps(*frames);
    clip.frames = std::move(*frames);
    clips.push_back(std::move(clip));
  }
  if (clips.empty()) {
    return fail(traces_dir + ": no <video stem>.jsonl trace matches an annotated video of " + gt_path);
  }
  return clips;
}

StateIntervals replay_states(const TemporalConfig& config, const ReplayClip& clip) {
  TemporalCore core(config);
  std::vector<std::int64_t> frames;
  std::vector<ZoneState> states;
  frames.reserve(clip.frames.size());
  states.reserve(clip.frames.size());
  for (const auto& f : clip.frames) {
    frames.push_back(f.frame);
    states.push_back(core.step(f).state);
  }
  return to_intervals(frames, states);
}

StateIntervals threshold_states(const ReplayClip& clip, const TemporalConfig& config, bool use_verification) {
  const CueScorer scorer(config.cue_groups, config.cue_scoring);
  std::vector<std::int64_t> frames;
  std::vector<ZoneState> states;
  for (const auto& f : clip.frames) {
    const double y = scorer.score(f.detections);
    const double s = use_verification ? fuse_scores(y, f.clip, config.fusion) : y;
    frames.push_back(f.frame);
    states.push_back(s >= config.state_machine.entry_threshold      ? ZoneState::kInside
                     : s >= config.state_machine.approach_threshold ? ZoneState::kApproaching
                                                                    : ZoneState::kOutside);
  }
  return to_intervals(frames, states);
}

Score score_config(const TemporalConfig& config, const std::vector<ReplayClip>& clips,
                   const std::vector<std::size_t>& subset, const Objective& objective) {
  PooledCounts counts;
  auto one = [&](const ReplayClip& clip) {
    accumulate_counts(clip.gt, replay_states(config, clip), clip.fps, objective.min_event_overlap_frames,
                      counts);
  };
  if (subset.empty()) {
    for (const auto& c : clips) one(c);
  } else {
    for (const std::size_t i : subset) one(clips[i]);
  }
  Score s;
  s.metrics = pooled_metrics(counts);
  s.feasible = s.metrics.false_activations_per_hour <= objective.max_false_activations_per_hour;
  s.objective =
      s.metrics.event_f1.value_or(0.0) -
      objective.flicker_penalty * std::max(0.0, s.metrics.flicker_per_min - s.metrics.gt_flicker_per_min);
  return s;
}

bool better(const Score& a, const Score& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (!a.feasible) return a.metrics.false_activations_per_hour < b.metrics.false_activations_per_hour;
  if (a.objective != b.objective) return a.objective > b.objective;
  return a.metrics.false_activations_per_hour < b.metrics.false_activations_per_hour;
}

void split_clips(const std::vector<ReplayClip>& clips, double fraction, std::vector<std::size_t>& train,
                 std::vector<std::size_t>& holdout) {
  train.clear();
  holdout.clear();
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const double u = static_cast<double>(fnv1a(clips[i].video) >> 11) / 9007199254740992.0;  // [0, 1)
    (u < fraction ? holdout : train).push_back(i);
  }
  // Never calibrate on nothing: with very few clips the split may put all of them on one side.
  if (train.empty()) std::swap(train, holdout);
}

CalibrationResult calibrate(const TemporalConfig& base, const std::vector<ReplayClip>& clips,
                            const CalibrationOptions& options,
                            const std::function<void(int, int, const Candidate&)>& progress) {
  CalibrationResult r;
  split_clips(clips, options.holdout_fraction, r.train, r.holdout);
  const Objective& obj = options.objective;
  const int total = 1 + options.random_candidates + options.refine_rounds * options.refine_batch;

  std::vector<TemporalConfig> configs = {base};
  for (int i = 0; i < options.random_candidates; ++i) {
    std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(i));
    configs.push_back(random_config(base, options.space, rng));
  }
  // Random phase in chunks so progress can be reported from this thread.
  const std::size_t chunk = 32;
  for (std::size_t at = 0; at < configs.size(); at += chunk) {
    const std::vector<TemporalConfig> part(
        configs.begin() + static_cast<std::ptrdiff_t>(at),
        configs.begin() + static_cast<std::ptrdiff_t>(std::min(configs.size(), at + chunk)));
    const auto scores = score_batch(part, clips, r.train, obj, options.threads);
    for (std::size_t i = 0; i < part.size(); ++i) {
      r.all.push_back(Candidate{part[i], scores[i]});
      if (r.all.size() == 1) r.baseline = r.all.front();
      if (r.all.size() == 1 || better(scores[i], r.best.train)) r.best = r.all.back();
    }
    if (progress) progress(static_cast<int>(r.all.size()), total, r.best);
  }
  for (int round = 0; round < options.refine_rounds; ++round) {
    const double sigma =
        0.02 + 0.13 * (1.0 - static_cast<double>(round) / std::max(1, options.refine_rounds));
    std::vector<TemporalConfig> batch;
    for (int j = 0; j < options.refine_batch; ++j) {
      std::mt19937_64 rng(options.seed * 0xD1B54A32D192ED03ULL +
                          static_cast<std::uint64_t>(round * 1000 + j));
      batch.push_back(perturb(r.best.config, options.space, sigma, rng));
    }
    const auto scores = score_batch(batch, clips, r.train, obj, options.threads);
    for (std::size_t i = 0; i < batch.size(); ++i) {
      r.all.push_back(Candidate{batch[i], scores[i]});
      if (better(scores[i], r.best.train)) r.best = r.all.back();
    }
    if (progress) progress(static_cast<int>(r.all.size()), total, r.best);
  }
  if (!r.holdout.empty()) {
    const auto hs = score_batch({r.baseline.config, r.best.config}, clips, r.holdout, obj, options.threads);
    r.baseline_holdout = hs[0];
    r.best_holdout = hs[1];
  }
  return r;
}

std::vector<AblationRow> ablate(const TemporalConfig& config, const std::vector<ReplayClip>& clips,
                                const Objective& objective) {
  auto score_states = [&](const std::function<StateIntervals(const ReplayClip&)>& states_of) {
    PooledCounts counts;
    for (const auto& c : clips)
      accumulate_counts(c.gt, states_of(c), c.fps, objective.min_event_overlap_frames, counts);
    Score s;
    s.metrics = pooled_metrics(counts);
    s.feasible = s.metrics.false_activations_per_hour <= objective.max_false_activations_per_hour;
    s.objective = s.metrics.event_f1.value_or(0.0);
    return s;
  };
  TemporalConfig no_ema = config;
  no_ema.fusion.ema_beta = 1.0;  // c_ema = c_fused: smoothing off, everything else unchanged
  std::vector<AblationRow> rows;
  rows.push_back({"detector only", "per-frame threshold on c_yolo",
                  score_states([&](const ReplayClip& c) { return threshold_states(c, config, false); })});
  rows.push_back({"+ verification", "per-frame threshold on c_fused",
                  score_states([&](const ReplayClip& c) { return threshold_states(c, config, true); })});
  rows.push_back({"+ hysteresis", "state machine on c_fused, EMA off (beta = 1)",
                  score_states([&](const ReplayClip& c) { return replay_states(no_ema, c); })});
  rows.push_back({"full system (+ EMA)", "configured temporal core",
                  score_states([&](const ReplayClip& c) { return replay_states(config, c); })});
  return rows;
}

}  // namespace workzone::eval
