#pragma once
// Calibration and ablation on replayed perception: the temporal stages re-run on recorded traces (no
// networks), scored with the pooled event metrics of metrics.hpp. See docs/metrics.md for definitions.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "workzone/core/result.hpp"
#include "workzone/core/types.hpp"
#include "workzone/eval/dataset.hpp"
#include "workzone/eval/metrics.hpp"
#include "workzone/temporal/temporal_core.hpp"

namespace workzone::eval {

/// One labelled clip: its replayable perception trace and its ground truth.
struct ReplayClip {
  std::string video;  // GT key, e.g. "drive.mp4"
  std::vector<FramePerception> frames;
  StateIntervals gt;
  double fps = 30.0;  // median dframe/dtime of the trace (30 when the trace has no usable timing)
};

/// Loads every GT video (with at least one interval) that has `<traces_dir>/<video stem>.jsonl`
/// (the GT key minus its extension). Errors name the file and line; a GT with no trace is skipped.
Result<std::vector<ReplayClip>> load_replay_dataset(const std::string& gt_path,
                                                    const std::string& traces_dir);

/// Per-frame replay result as interval lists (sample-and-hold over strided traces).
StateIntervals replay_states(const TemporalConfig& config, const ReplayClip& clip);

struct Objective {
  double max_false_activations_per_hour = 5.0;  // the paper's constraint
  // Subtracted from event F1 per state change per minute above the ground truth's own rate, so a
  // configuration does not buy F1 with a flickering display.
  double flicker_penalty = 0.02;
  int min_event_overlap_frames = 1;
};

struct Score {
  PooledMetrics metrics;
  double objective = 0;  // event F1 - flicker penalty
  bool feasible = false;
};

/// Scores one configuration on `clips` (all of them when `subset` is empty).
Score score_config(const TemporalConfig& config, const std::vector<ReplayClip>& clips,
                   const std::vector<std::size_t>& subset, const Objective& objective);

/// True when a is better: feasible first, then higher objective, then fewer false activations.
bool better(const Score& a, const Score& b);

struct SearchSpace {
  double ema_beta[2] = {0.05, 1.0};
  double approach_threshold[2] = {0.05, 0.6};
  double entry_threshold[2] = {0.3, 0.95};
  double exit_threshold[2] = {0.05, 0.9};
  double outside_confirm_s[2] = {0.0, 3.0};
  double approach_timeout_s[2] = {5.0, 60.0};
  double clip_gate[2] = {0.2, 0.9};
  double yolo_weight[2] = {0.3, 1.0};
};

struct CalibrationOptions {
  int random_candidates = 240;  // uniform samples of the space (the defaults are always candidate 0)
  int refine_rounds = 20;       // rounds of local perturbation around the best so far
  int refine_batch = 8;         // candidates per round
  int threads = 2;
  std::uint64_t seed = 1;
  double holdout_fraction = 0.3;  // share of clips held out (by a hash of the video name)
  Objective objective;
  SearchSpace space;
};

struct Candidate {
  TemporalConfig config;
  Score train;
};

struct CalibrationResult {
  std::vector<std::size_t> train;  // clip indices
  std::vector<std::size_t> holdout;
  Candidate baseline;  // the input configuration
  Candidate best;
  std::vector<Candidate> all;  // every evaluated candidate, in evaluation order
  Score baseline_holdout;
  Score best_holdout;
};

/// Deterministic split: a clip is held out when FNV-1a(video) maps below `fraction`.
void split_clips(const std::vector<ReplayClip>& clips, double fraction, std::vector<std::size_t>& train,
                 std::vector<std::size_t>& holdout);

/// Random search then local refinement, on `options.threads` threads; `progress(done, total)` is called from
/// the calling thread. Results do not depend on the thread count.
CalibrationResult calibrate(const TemporalConfig& base, const std::vector<ReplayClip>& clips,
                            const CalibrationOptions& options,
                            const std::function<void(int, int, const Candidate&)>& progress = {});

/// The paper's ablation rows (docs/metrics.md defines each precisely).
struct AblationRow {
  std::string name;
  std::string notes;
  Score score;
};
std::vector<AblationRow> ablate(const TemporalConfig& config, const std::vector<ReplayClip>& clips,
                                const Objective& objective);

/// A clip's states with a memoryless threshold on a per-frame score (ablation rows without hysteresis).
StateIntervals threshold_states(const ReplayClip& clip, const TemporalConfig& config, bool use_verification);

}  // namespace workzone::eval
