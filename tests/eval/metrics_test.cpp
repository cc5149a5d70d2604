#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "workzone/eval/dataset.hpp"
#include "workzone/eval/metrics.hpp"
#include "workzone/eval/report.hpp"

namespace workzone::eval {
namespace {

// Matches a value to the digits printed in reference-implementation §4.2 (half a unit in the last place).
void expect_printed(const MetricMap& m, const std::string& key, double printed, int decimals) {
  ASSERT_TRUE(m.count(key)) << key;
  ASSERT_TRUE(m.at(key).has_value()) << key;
  EXPECT_NEAR(*m.at(key), printed, 0.5 * std::pow(10.0, -decimals) + 1e-12) << key;
}

// §4.2 "Verified golden example": stride-2 CSV, time_sec = f/30 rounded to 4 decimals.
std::string golden_csv() {
  std::string csv = "frame,time_sec,state,c_yolo,c_fused,c_ema\n";
  for (int f = 0; f <= 900; f += 2) {
    const char* s = f < 160   ? "OUTSIDE"
                    : f < 240 ? "APPROACHING"
                    : f < 330 ? "INSIDE"
                    : f < 420 ? "EXITING"
                              : "OUTSIDE";
    char line[128];
    std::snprintf(line, sizeof line, "%d,%.4f,%s,0.5,0.5,0.5\n", f, f / 30.0, s);
    csv += line;
  }
  return csv;
}

StateIntervals golden_gt() {
  return {{"outside", {{0, 150}, {423, 900}}},
          {"approaching", {{151, 228}}},
          {"inside", {{229, 338}}},
          {"exiting", {{339, 422}}}};
}

TEST(EvalGolden, ReferenceExampleReproducesPrintedDigits) {
  auto pred = parse_timeline_csv(golden_csv(), "golden.csv");
  ASSERT_TRUE(pred) << pred.error().message;
  EvalOptions opt;
  opt.transition_tolerance_frames = 15;
  const MetricMap m = evaluate_video(golden_gt(), *pred, opt);

  EXPECT_DOUBLE_EQ(*m.at("total_frames"), 901);
  EXPECT_DOUBLE_EQ(*m.at("frame_accuracy"), 869.0 / 901.0);
  expect_printed(m, "frame_accuracy", 0.96448, 5);
  EXPECT_DOUBLE_EQ(*m.at("time_in_error_frames"), 32);
  EXPECT_DOUBLE_EQ(*m.at("transition_precision"), 1.0);
  EXPECT_DOUBLE_EQ(*m.at("transition_recall"), 1.0);
  EXPECT_DOUBLE_EQ(*m.at("transition_accuracy"), 1.0);
  EXPECT_DOUBLE_EQ(*m.at("event_precision"), 1.0);
  EXPECT_DOUBLE_EQ(*m.at("event_recall"), 1.0);
  EXPECT_DOUBLE_EQ(*m.at("entry_timing_mae_frames"), 11);
  EXPECT_DOUBLE_EQ(*m.at("advisory_start_error_frames"), 9);
  expect_printed(m, "lead_time_sec", 2.30115, 5);
  expect_printed(m, "late_advisory_rate", 0.033088, 6);
  expect_printed(m, "advisory_coverage_ratio", 0.955882, 6);
  expect_printed(m, "iou_outside", 0.98128, 5);
  expect_printed(m, "iou_approaching", 0.77528, 5);
  expect_printed(m, "iou_inside", 0.81818, 5);
  expect_printed(m, "iou_exiting", 0.87097, 5);
  expect_printed(m, "mean_iou", 0.86143, 5);
  expect_printed(m, "macro_precision", 0.93594, 5);
  expect_printed(m, "macro_recall", 0.91677, 5);
  expect_printed(m, "macro_f1", 0.92375, 5);
  expect_printed(m, "fps_estimate", 29.985, 3);

  // Additions: transitions are off by +9, +11, -9 and -3 frames, so only exit->outside matches at ±5.
  EXPECT_DOUBLE_EQ(*m.at("transition_recall_tol0"), 0.0);
  EXPECT_DOUBLE_EQ(*m.at("transition_recall_tol5"), 0.25);
  EXPECT_DOUBLE_EQ(*m.at("transition_recall_tol15"), 1.0);
  EXPECT_DOUBLE_EQ(*m.at("transition_accuracy_tol30"), 1.0);
  EXPECT_DOUBLE_EQ(*m.at("pred_state_changes"), 4);
  EXPECT_DOUBLE_EQ(*m.at("flicker_per_min"), 4.0 / (901.0 / *m.at("fps_estimate") / 60.0));
  EXPECT_DOUBLE_EQ(*m.at("false_activation_count"), 0);
  EXPECT_DOUBLE_EQ(*m.at("false_activations_per_hour"), 0);
}

TEST(EvalMetrics, FalseActivationsOverlapEventsAndNoneOnEmptyDenominators) {
  // GT: one INSIDE event; pred: two INSIDE events, one a false activation in GT-outside time.
  const StateIntervals gt = {{"outside", {{0, 99}, {200, 299}}}, {"inside", {{100, 199}}}};
  VideoPrediction pred;
  pred.fps = 10.0;
  pred.states = {{"outside", {{0, 109}, {200, 239}, {260, 299}}},
                 {"inside", {{110, 150}, {160, 199}, {240, 259}}},
                 {"approaching", {{151, 159}}}};
  const MetricMap m = evaluate_video(gt, pred, EvalOptions{});
  EXPECT_DOUBLE_EQ(*m.at("event_recall"), 1.0);
  EXPECT_DOUBLE_EQ(*m.at("event_precision"),
                   1.0 / 3.0);  // one-to-one: the second overlapping event is unmatched
  EXPECT_DOUBLE_EQ(*m.at("event_overlap_precision"), 2.0 / 3.0);  // paper: both overlapping events count
  EXPECT_DOUBLE_EQ(*m.at("event_overlap_recall"), 1.0);
  EXPECT_DOUBLE_EQ(*m.at("false_activation_count"), 1);
  EXPECT_DOUBLE_EQ(*m.at("false_activation_rate"), 20.0 / 200.0);
  // 300 frames at 10 fps = 0.5 min.
  EXPECT_DOUBLE_EQ(*m.at("false_activations_per_minute"), 2.0);
  EXPECT_DOUBLE_EQ(*m.at("false_activations_per_hour"), 120.0);
  EXPECT_DOUBLE_EQ(*m.at("false_activation_events"), 1);  // the 240-259 run touches no GT zone
  EXPECT_DOUBLE_EQ(*m.at("false_activation_events_per_hour"), 120.0);
  EXPECT_DOUBLE_EQ(*m.at("flicker_per_min"), 6.0 / 0.5);
  EXPECT_FALSE(m.at("iou_exiting").has_value());
  EXPECT_DOUBLE_EQ(*m.at("entry_timing_mae_frames"), 10);
  EXPECT_DOUBLE_EQ(*m.at("mean_activation_persistence_frames"), (90.0 + 20.0) / 2.0);
}

TEST(EvalMetrics, PaintingOrderLetsOutsideWinOverlaps) {
  const StateIntervals gt = {{"outside", {{0, 10}}}, {"approaching", {{10, 20}}}};
  const auto labels = paint_labels(gt, 21);
  EXPECT_EQ(labels[10], kOut);
  EXPECT_EQ(labels[11], kApp);
}

TEST(EvalMetrics, NoTimeColumnNullsSecondsMetrics) {
  auto pred = parse_timeline_csv("Frame,State,Score\n0,OUT,0.1\n10,IN,0.9\n20,out,0.1\n", "sota_x.csv");
  ASSERT_TRUE(pred) << pred.error().message;
  EXPECT_FALSE(pred->fps.has_value());
  const StateIntervals gt = {{"outside", {{0, 9}, {20, 25}}}, {"inside", {{10, 19}}}};
  const MetricMap m = evaluate_video(gt, *pred, EvalOptions{});
  EXPECT_FALSE(m.at("lead_time_sec").has_value());
  EXPECT_FALSE(m.at("false_activations_per_minute").has_value());
  EXPECT_DOUBLE_EQ(*m.at("frame_accuracy"), 1.0);
}

TEST(EvalSummary, PopulationStdAndMeanIgnoringNone) {
  MetricMap a = {{"x", 1.0}, {"y", std::nullopt}};
  MetricMap b = {{"x", 3.0}, {"y", 5.0}};
  const MetricMap s = summarise({&a, &b});
  EXPECT_DOUBLE_EQ(*s.at("x_mean"), 2.0);
  EXPECT_DOUBLE_EQ(*s.at("x_std"), 1.0);
  EXPECT_DOUBLE_EQ(*s.at("x_n"), 2.0);
  EXPECT_DOUBLE_EQ(*s.at("y_mean"), 5.0);
  EXPECT_DOUBLE_EQ(*s.at("y_std"), 0.0);
  EXPECT_DOUBLE_EQ(*s.at("y_n"), 1.0);
}

TEST(EvalReportTest, SkipsEmptyAndMissingVideos) {
  GroundTruth gt = {
      {"a.mp4", golden_gt()}, {"empty.mp4", {{"outside", {}}, {"inside", {}}}}, {"missing.mp4", golden_gt()}};
  auto pred = parse_timeline_csv(golden_csv(), "a_timeline.csv");
  ASSERT_TRUE(pred);
  Predictions preds = {{"a.mp4", *pred}};
  const EvalReport r = evaluate(gt, preds, EvalOptions{});
  ASSERT_EQ(r.videos.size(), 3U);
  EXPECT_EQ(*r.videos[1].error, "empty_ground_truth");
  EXPECT_EQ(*r.videos[2].error, "missing predictions or states");
  EXPECT_DOUBLE_EQ(*r.summary.at("videos_evaluated"), 1);
  EXPECT_DOUBLE_EQ(*r.summary.at("videos_total"), 3);
  const auto j = report_to_json(r, EvalOptions{});
  EXPECT_EQ(j["per_video"]["empty.mp4"]["error"], "empty_ground_truth");
  EXPECT_TRUE(j["summary"]["lead_time_sec_mean"].is_number());
}

}  // namespace
}  // namespace workzone::eval
