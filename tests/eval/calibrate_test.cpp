#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "workzone/eval/calibrate.hpp"
#include "workzone/eval/html_report.hpp"
#include "workzone/eval/plots.hpp"
#include "workzone/eval/synthetic_clips.hpp"

namespace workzone::eval {
namespace {
namespace fs = std::filesystem;

TEST(EvalPooled, HandComputedCounts) {
  const StateIntervals gt = {{"outside", {{0, 9}, {20, 39}}}, {"inside", {{10, 19}}}};
  const StateIntervals pred = {
      {"outside", {{0, 4}, {13, 24}, {30, 39}}}, {"inside", {{5, 12}}}, {"approaching", {{25, 29}}}};
  PooledCounts c;
  accumulate_counts(gt, pred, 10.0, 1, c);
  EXPECT_DOUBLE_EQ(c.false_activations, 2);
  EXPECT_DOUBLE_EQ(c.pred_changes, 4);
  EXPECT_DOUBLE_EQ(c.gt_changes, 2);
  EXPECT_DOUBLE_EQ(c.seconds, 4.0);
  const PooledMetrics m = pooled_metrics(c);
  EXPECT_DOUBLE_EQ(*m.event_f1, 1.0);
  // Two onsets of "GT outside, prediction active", but the first is the INSIDE event starting early:
  // only the APPROACHING run at 25-29 touches no GT zone.
  EXPECT_DOUBLE_EQ(m.false_activation_onsets_per_hour, 2.0 / 4.0 * 3600.0);
  EXPECT_DOUBLE_EQ(c.false_activation_events, 1);
  EXPECT_DOUBLE_EQ(m.false_activations_per_hour, 1.0 / 4.0 * 3600.0);
  EXPECT_DOUBLE_EQ(m.flicker_per_min, 60.0);
  EXPECT_DOUBLE_EQ(m.gt_flicker_per_min, 30.0);
}

TEST(EvalReplay, StridedTraceIsSampleAndHold) {
  ReplayClip clip;
  clip.gt = {{"outside", {{0, 9}}}};
  for (int f = 0; f < 10; f += 3) {
    FramePerception p;
    p.frame = f;
    p.time_sec = f / 30.0;
    // Strong evidence from frame 6 on: EMA(beta 1) = c_yolo, so the machine leaves OUTSIDE at frame 6.
    if (f >= 6) {
      for (const char* cls : {"Cone", "Arrow Board", "Work Vehicle", "Worker"}) {
        p.detections.push_back(Detection{cls, 0.95F, cv::Rect2f(0, 0, 10, 10)});
      }
    }
    clip.frames.push_back(p);
  }
  TemporalConfig cfg;
  cfg.fusion.ema_beta = 1.0;
  const StateIntervals s = replay_states(cfg, clip);
  ASSERT_EQ(s.at("outside").size(), 1U);
  EXPECT_EQ(s.at("outside")[0].start, 0);
  EXPECT_EQ(s.at("outside")[0].end, 5);
  std::int64_t last = 0;
  for (const auto& [name, list] : s) {
    for (const auto& iv : list) last = std::max(last, iv.end);
  }
  EXPECT_EQ(last, 9);
  // The threshold rows of the ablation: memoryless, INSIDE as soon as c >= entry_threshold.
  const StateIntervals t = threshold_states(clip, cfg, false);
  EXPECT_EQ(t.at("inside")[0].start, 6);
}

TEST(EvalCalibrate, ImprovesOnTrainingClipsAndIsThreadCountIndependent) {
  const auto clips = make_synthetic_clips(24, 5);
  CalibrationOptions opt;
  opt.random_candidates = 80;
  opt.refine_rounds = 3;
  opt.refine_batch = 4;
  opt.holdout_fraction = 0.25;
  opt.threads = 2;
  int calls = 0;
  const auto r2 = calibrate(TemporalConfig{}, clips, opt, [&](int done, int total, const Candidate&) {
    ++calls;
    EXPECT_LE(done, total);
  });
  EXPECT_GT(calls, 0);
  EXPECT_EQ(r2.all.size(), 1U + 80U + 12U);
  EXPECT_EQ(r2.train.size() + r2.holdout.size(), clips.size());
  EXPECT_FALSE(r2.holdout.empty());
  // The defaults break the constraint on these clips (strong false bursts); the search must find a
  // configuration that does not.
  EXPECT_FALSE(r2.baseline.train.feasible);
  EXPECT_TRUE(r2.best.train.feasible);
  EXPECT_LE(r2.best.train.metrics.false_activations_per_hour, opt.objective.max_false_activations_per_hour);
  EXPECT_FALSE(better(r2.baseline.train, r2.best.train));
  for (const auto& c : r2.all) EXPECT_FALSE(better(c.train, r2.best.train));
  opt.threads = 1;
  const auto r1 = calibrate(TemporalConfig{}, clips, opt);
  EXPECT_DOUBLE_EQ(r1.best.config.fusion.ema_beta, r2.best.config.fusion.ema_beta);
  EXPECT_DOUBLE_EQ(r1.best.config.state_machine.entry_threshold,
                   r2.best.config.state_machine.entry_threshold);
  EXPECT_DOUBLE_EQ(r1.best.train.objective, r2.best.train.objective);
}

TEST(EvalAblate, FourRowsInPaperOrder) {
  const auto clips = make_synthetic_clips(10, 3);
  const auto rows = ablate(TemporalConfig{}, clips, Objective{});
  ASSERT_EQ(rows.size(), 4U);
  EXPECT_EQ(rows[0].name, "detector only");
  EXPECT_EQ(rows[3].name, "full system (+ EMA)");
  // Hysteresis removes most of the per-frame threshold's state changes.
  EXPECT_LT(rows[2].score.metrics.flicker_per_min, 0.5 * rows[0].score.metrics.flicker_per_min);
  // These clips carry verifier scores, so the verification row differs from the detector-only row.
  EXPECT_NE(rows[1].score.metrics.flicker_per_min, rows[0].score.metrics.flicker_per_min);
}

TEST(EvalHtml, Base64AndSelfContainedPage) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
  const fs::path d = fs::temp_directory_path() / ("workzone_eval_html_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d / "plots");
  ASSERT_TRUE(write_png(plot_pareto({{1.0, 0.5, false}, {3.0, 0.8, true}}, 5.0, "t"),
                        (d / "plots" / "pareto.png").string()));
  std::ofstream(d / "metrics.json")
      << R"({"per_video": {"a.mp4": {"frame_accuracy": 0.5}}, "summary": {"frame_accuracy_mean": 0.5,
    "frame_accuracy_std": 0.0, "frame_accuracy_n": 1, "videos_evaluated": 1, "videos_total": 1}})";
  auto html = build_html_report(d.string());
  ASSERT_TRUE(html) << html.error().message;
  EXPECT_NE(html->find("data:image/png;base64,iVBORw0KGgo"), std::string::npos);  // PNG magic, inlined
  EXPECT_NE(html->find("<td>frame_accuracy</td><td>0.5000</td>"), std::string::npos);
  EXPECT_EQ(html->find("src=\"http"), std::string::npos);
  EXPECT_EQ(html->find("<video"), std::string::npos);  // no overlay, no video
  fs::remove_all(d);
  EXPECT_FALSE(build_html_report(d.string()));
}

TEST(EvalHtml, EmbedsAnOverlayVideoInline) {
  const fs::path d = fs::temp_directory_path() / ("workzone_eval_html_video_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d / "runs" / "drive");
  // The bytes need not be a real video: the page inlines what is there, base64-encoded.
  std::ofstream(d / "runs" / "drive" / "overlay.mp4", std::ios::binary) << "foobar";
  std::ofstream(d / "runs" / "drive" / "drive.mp4", std::ios::binary) << "not an overlay";
  auto html = build_html_report(d.string());
  ASSERT_TRUE(html) << html.error().message;
  EXPECT_NE(html->find("<video controls"), std::string::npos);
  EXPECT_NE(html->find("src=\"data:video/mp4;base64,Zm9vYmFy\""), std::string::npos);
  EXPECT_NE(html->find("<figcaption>runs/drive/overlay.mp4</figcaption>"), std::string::npos);
  EXPECT_EQ(html->find("bm90IGFuIG92ZXJsYXk"), std::string::npos);  // the input video is not embedded
  fs::remove_all(d);
}

}  // namespace
}  // namespace workzone::eval
