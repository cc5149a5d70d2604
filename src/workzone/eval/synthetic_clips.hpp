#pragma once
// Small labelled replay clips with known structure, for calibration tests and the evaluation benchmark
// (the rendered `workzone synth` drives are the realistic material; these are cheap and deterministic).
#include <cstdint>
#include <vector>

#include "workzone/eval/calibrate.hpp"

namespace workzone::eval {

struct SyntheticClipOptions {
  int frames = 900;  // per clip, at `fps`
  double fps = 30.0;
  int stride = 1;               // processed every k-th frame
  double false_burst_rate = 2;  // mean false-evidence bursts per clip, in GT-outside time
  double noise = 0.08;          // std of the per-frame score noise
};

/// One work zone per clip (outside, approaching, inside, exiting, outside), cue detections whose scores
/// follow the zone, false bursts outside it, and a verifier score that is high inside and low on bursts.
std::vector<ReplayClip> make_synthetic_clips(int count, std::uint64_t seed,
                                             const SyntheticClipOptions& options = {});

}  // namespace workzone::eval
