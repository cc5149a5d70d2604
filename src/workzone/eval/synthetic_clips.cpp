#include "workzone/eval/synthetic_clips.hpp"

#include <algorithm>
#include <random>
#include <string>

namespace workzone::eval {

std::vector<ReplayClip> make_synthetic_clips(int count, std::uint64_t seed, const SyntheticClipOptions& o) {
  std::vector<ReplayClip> clips;
  for (int k = 0; k < count; ++k) {
    std::mt19937_64 rng(seed * 1000003ULL + static_cast<std::uint64_t>(k));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> noise(0.0, o.noise);
    const int n = o.frames;
    const int a = static_cast<int>(n * (0.10 + 0.15 * u(rng)));                       // approaching starts
    const int b = a + static_cast<int>(n * (0.06 + 0.08 * u(rng)));                   // inside starts
    const int c = b + static_cast<int>(n * (0.15 + 0.25 * u(rng)));                   // exiting starts
    const int d = std::min(n - 2, c + static_cast<int>(n * (0.03 + 0.06 * u(rng))));  // outside again
    ReplayClip clip;
    clip.video = "synthetic_" + std::to_string(k) + ".mp4";
    clip.fps = o.fps;
    clip.gt = {{"outside", {{0, a - 1}, {d, n - 1}}},
               {"approaching", {{a, b - 1}}},
               {"inside", {{b, c - 1}}},
               {"exiting", {{c, d - 1}}}};
    // False evidence bursts in the outside stretches: 0.5-2 s of moderate detector scores.
    std::vector<std::pair<int, int>> bursts;
    std::poisson_distribution<int> nb(o.false_burst_rate);
    for (int i = nb(rng); i > 0; --i) {
      const int len = static_cast<int>(o.fps * (0.5 + 1.5 * u(rng)));
      const bool early = u(rng) < 0.5 && a > len + 10;
      const int lo = early ? 0 : d + 5;
      const int hi = early ? a - len - 5 : n - len - 1;
      if (hi <= lo) continue;
      const int s = lo + static_cast<int>((hi - lo) * u(rng));
      bursts.emplace_back(s, s + len);
    }
    for (int f = 0; f < n; f += o.stride) {
      double level = 0.05;  // the zone's true evidence at this frame
      if (f >= a && f < b) level = 0.3 + 0.5 * (f - a) / std::max(1, b - a);
      if (f >= b && f < c) level = 0.85;
      if (f >= c && f < d) level = 0.85 - 0.6 * (f - c) / std::max(1, d - c);
      bool burst = false;
      for (const auto& [s, e] : bursts) burst = burst || (f >= s && f < e);
      if (burst) level = std::max(level, 0.55 + 0.25 * u(rng));
      FramePerception p;
      p.frame = f;
      p.time_sec = f / o.fps;
      auto add = [&](const char* cls, double score) {
        score = std::clamp(score + noise(rng), 0.0, 1.0);
        if (score > 0.05)
          p.detections.push_back(Detection{cls, static_cast<float>(score), cv::Rect2f(100, 100, 20, 40)});
      };
      add("Cone", level + 0.1);
      add("Temporary Traffic Control Sign", level);
      add("Worker", level - 0.1);
      add("Work Vehicle", level - 0.15);
      // The verifier sees through bursts: high only inside the zone.
      const bool zone = f >= a && f < d;
      p.clip = std::clamp((zone ? 0.8 : 0.15) + noise(rng), 0.0, 1.0);
      clip.frames.push_back(std::move(p));
    }
    clips.push_back(std::move(clip));
  }
  return clips;
}

}  // namespace workzone::eval
