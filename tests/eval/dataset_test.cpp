#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "workzone/eval/dataset.hpp"

namespace workzone::eval {
namespace {
namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("workzone_eval_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

TEST(EvalDataset, GroundTruthNormalisesSwapsSortsAndSkipsNull) {
  auto gt = parse_ground_truth(R"({"v.mp4": {"inside": [[30, 20], [1, 5]], "exiting": null, "outside": []}})",
                               "gt.json");
  ASSERT_TRUE(gt) << gt.error().message;
  const auto& s = gt->at("v.mp4");
  EXPECT_EQ(s.count("exiting"), 0U);
  ASSERT_EQ(s.at("inside").size(), 2U);
  EXPECT_EQ(s.at("inside")[0].start, 1);
  EXPECT_EQ(s.at("inside")[1].start, 20);
  EXPECT_EQ(s.at("inside")[1].end, 30);
}

TEST(EvalDataset, MalformedGroundTruthNamesFileAndLine) {
  auto bad_json = parse_ground_truth(
      "{\n  \"a.mp4\": {\"inside\": [[1, 2]]},\n  \"b.mp4\": {\"inside\": [[1 2]]}\n}", "gt.json");
  ASSERT_FALSE(bad_json);
  EXPECT_NE(bad_json.error().message.find("gt.json:3"), std::string::npos) << bad_json.error().message;
  auto bad_shape = parse_ground_truth(
      "{\n  \"a.mp4\": {\"inside\": [[1, 2]]},\n  \"b.mp4\": {\"inside\": [[1, 2, 3]]}\n}", "gt.json");
  ASSERT_FALSE(bad_shape);
  EXPECT_NE(bad_shape.error().message.find("gt.json:3"), std::string::npos) << bad_shape.error().message;
  EXPECT_NE(bad_shape.error().message.find("b.mp4"), std::string::npos);
}

TEST(EvalDataset, MalformedTimelineNamesFileAndLine) {
  auto r = parse_timeline_csv("frame,time_sec,state\n0,0.0,OUTSIDE\nx,0.1,INSIDE\n", "t.csv");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("t.csv:3"), std::string::npos) << r.error().message;
  auto no_state = parse_timeline_csv("frame,time_sec\n0,0.0\n", "t.csv");
  ASSERT_FALSE(no_state);
  EXPECT_NE(no_state.error().message.find("t.csv:1"), std::string::npos);
  auto bad_time = parse_timeline_csv("frame,time_sec,state\n0,zero,OUTSIDE\n", "t.csv");
  ASSERT_FALSE(bad_time);
  EXPECT_NE(bad_time.error().message.find("t.csv:2"), std::string::npos);
}

TEST(EvalDataset, SampleAndHoldBackfillsAndHolds) {
  // Unsorted rows, first row at frame 4: its label is back-filled to frame 0.
  auto r = parse_timeline_csv("FRAME,State,Time_Sec\n8,in,0.8\n4,approach,0.4\n12,Exit,1.2\n", "t.csv");
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r->states.at("approaching").size(), 1U);
  EXPECT_EQ(r->states.at("approaching")[0].start, 0);
  EXPECT_EQ(r->states.at("approaching")[0].end, 7);
  EXPECT_EQ(r->states.at("inside")[0].start, 8);
  EXPECT_EQ(r->states.at("inside")[0].end, 11);
  EXPECT_EQ(r->states.at("exiting")[0].start, 12);
  EXPECT_EQ(r->states.at("exiting")[0].end, 12);
  EXPECT_DOUBLE_EQ(*r->fps, 10.0);
}

TEST(EvalDataset, VideoKeys) {
  EXPECT_EQ(video_key_for_timeline("/x/sota_abc.csv"), "abc.mp4");
  EXPECT_EQ(video_key_for_timeline("/x/abc_timeline_fusion.csv"), "abc.mp4");
  EXPECT_EQ(video_key_for_timeline("/x/abc_calibrated.csv"), "abc.mp4");
  EXPECT_EQ(video_key_for_timeline("/runs/abc_snippet/timeline.csv"), "abc_snippet.mp4");
}

TEST(EvalDataset, DirectorySelectionDefaultAndReferenceCompatible) {
  const fs::path d = temp_dir("dir");
  write(d / "a_timeline.csv", "frame,state\n0,OUTSIDE\n");
  write(d / "sota_b.csv", "Frame,State,Score\n0,INSIDE,0.9\n");
  write(d / "c" / "timeline.csv", "frame,state\n0,OUTSIDE\n");
  auto all = read_predictions(d.string());
  ASSERT_TRUE(all) << all.error().message;
  EXPECT_EQ(all->size(), 3U);
  EXPECT_EQ(all->count("b.mp4"), 1U);
  EXPECT_EQ(all->count("c.mp4"), 1U);
  PredictionReadOptions ref;
  ref.reference_file_selection = true;
  auto shadowed = read_predictions(d.string(), ref);
  ASSERT_TRUE(shadowed);
  EXPECT_EQ(shadowed->count("b.mp4"), 0U);  // the reference ignores sota_*.csv next to *_timeline*.csv
  fs::remove_all(d);
}

TEST(EvalDataset, PredictionJsonForm) {
  auto p = parse_prediction_json(R"({"v.mp4": {"fps": 30, "states": {"INSIDE": [[5, 9]]}, "detections": []},
                                     "w.mp4": {"fps": null}})",
                                 "pred.json");
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p->count("w.mp4"), 0U);
  EXPECT_DOUBLE_EQ(*p->at("v.mp4").fps, 30.0);
  EXPECT_EQ(p->at("v.mp4").states.at("inside")[0].end, 9);
}

TEST(EvalDataset, ReferenceAnnotationFiles) {
  const fs::path dir = fs::path(WORKZONE_SHARED_DIR) / "data" / "reference-annotations";
  if (!fs::exists(dir / "workzone_annotations_full.json"))
    GTEST_SKIP() << "reference annotations not found in " << dir;
  auto full = read_ground_truth((dir / "workzone_annotations_full.json").string());
  ASSERT_TRUE(full) << full.error().message;
  EXPECT_EQ(full->size(), 520U);
  const auto& sample = full->at("boston_042e1caf93114d3286c11ba14ddaa759_000001_00180_snippet.mp4");
  EXPECT_EQ(sample.at("approaching")[0].start, 151);
  EXPECT_EQ(sample.at("outside")[1].end, 900);
  auto boston = read_ground_truth((dir / "workzone_annotations.json").string());
  ASSERT_TRUE(boston) << boston.error().message;
  EXPECT_EQ(boston->size(), 692U);
  int empty = 0;
  for (const auto& [k, v] : *boston) {
    bool any = false;
    for (const auto& [s, l] : v) any = any || !l.empty();
    empty += any ? 0 : 1;
  }
  EXPECT_EQ(empty, 297);
}

}  // namespace
}  // namespace workzone::eval
