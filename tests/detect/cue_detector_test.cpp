// Synthetic scenes with known objects, rejection cases, the low-light path, and real frames (skipped
// without ../shared).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "workzone/config/config.hpp"
#include "workzone/detect/cue_detector.hpp"
#include "workzone/detect/detector_factory.hpp"
#include "workzone/detect/perception_io.hpp"
#include "workzone/temporal/cue_score.hpp"

using namespace workzone;

namespace {

const cv::Scalar kOrange(0, 110, 255);  // BGR fluorescent orange: H ~13, S 255, V 255
const cv::Scalar kWhite(235, 235, 235);

// 722x406 road scene: sky above the horizon (row 203), grey asphalt below, lane markings.
cv::Mat road_scene() {
  cv::Mat img(406, 722, CV_8UC3, cv::Scalar(200, 160, 120));
  cv::rectangle(img, {0, 203, 722, 203}, cv::Scalar(95, 95, 100), cv::FILLED);
  cv::line(img, {361, 210}, {200, 405}, kWhite, 3);
  cv::line(img, {361, 210}, {560, 405}, kWhite, 3);
  return img;
}

cv::Rect draw_cone(cv::Mat& img, int cx, int bottom, int h) {
  const int w = h * 2 / 3;
  std::vector<cv::Point> tri = {{cx, bottom - h}, {cx - w / 2, bottom}, {cx + w / 2, bottom}};
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{tri}, kOrange);
  // A white collar band at 55-70% of the height, as on MUTCD 28 in cones.
  const int y0 = bottom - h * 7 / 10;
  const int y1 = bottom - h * 55 / 100;
  cv::rectangle(img, cv::Rect(cx - w / 2, y0, w, y1 - y0) & cv::Rect(0, 0, img.cols, img.rows), kWhite,
                cv::FILLED);
  cv::fillPoly(img,
               std::vector<std::vector<cv::Point>>{{{cx, bottom - h}, {cx - w / 2, bottom}, {0, bottom}}},
               cv::Scalar(95, 95, 100));  // restore the asphalt left of the cone edge
  cv::fillPoly(img,
               std::vector<std::vector<cv::Point>>{{{cx, bottom - h}, {cx + w / 2, bottom}, {721, bottom}}},
               cv::Scalar(95, 95, 100));
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{{{cx, bottom - h}, {0, bottom - h}, {0, bottom}}},
               cv::Scalar(95, 95, 100));
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{{{cx, bottom - h}, {721, bottom - h}, {721, bottom}}},
               cv::Scalar(95, 95, 100));
  return {cx - w / 2, bottom - h, w, h};
}

cv::Rect draw_drum(cv::Mat& img, int cx, int bottom, int h) {
  const int w = h * 2 / 3;
  const cv::Rect box(cx - w / 2, bottom - h, w, h);
  const int band = h / 5;
  for (int i = 0; i < 5; ++i)
    cv::rectangle(img, cv::Rect(box.x, box.y + i * band, w, band), i % 2 == 0 ? kOrange : kWhite, cv::FILLED);
  return box;
}

cv::Rect draw_diamond(cv::Mat& img, int cx, int cy, int half) {
  std::vector<cv::Point> d = {{cx, cy - half}, {cx + half, cy}, {cx, cy + half}, {cx - half, cy}};
  cv::line(img, {cx, cy + half}, {cx, cy + 3 * half}, cv::Scalar(60, 60, 60), 3);  // post
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{d}, kOrange);
  cv::putText(img, "WORK", {cx - half / 2, cy + half / 8}, cv::FONT_HERSHEY_PLAIN, half / 28.0,
              cv::Scalar(0, 0, 0), 2);
  return {cx - half, cy - half, 2 * half, 2 * half};
}

std::vector<Detection> detect_steady(CueDetector& detector, const cv::Mat& img, int frames = 4) {
  std::vector<Detection> last;
  for (int i = 0; i < frames; ++i) {
    auto r = detector.detect(img);
    EXPECT_TRUE(r.has_value());
    if (r) last = *r;
  }
  return last;
}

double iou(const cv::Rect2f& a, const cv::Rect2f& b) {
  const double inter = (a & b).area();
  return inter / (a.area() + b.area() - inter);
}

const Detection* best_of(const std::vector<Detection>& dets, const std::string& cls) {
  const Detection* best = nullptr;
  for (const Detection& d : dets)
    if (d.class_name == cls && (!best || d.score > best->score)) best = &d;
  return best;
}

double c_yolo(const std::vector<Detection>& dets) { return CueScorer(CueGroupsConfig{}).score(dets); }

}  // namespace

TEST(CueDetector, FindsASyntheticConeWithItsBox) {
  cv::Mat img = road_scene();
  const cv::Rect cone = draw_cone(img, 520, 360, 90);
  CueDetector detector;
  const auto dets = detect_steady(detector, img);
  const Detection* d = best_of(dets, "Cone");
  ASSERT_NE(d, nullptr);
  EXPECT_GT(iou(d->box, cv::Rect2f(cone)), 0.6);
  EXPECT_GT(d->score, 0.8F);
}

TEST(CueDetector, FindsAStripedDrum) {
  cv::Mat img = road_scene();
  const cv::Rect drum = draw_drum(img, 200, 380, 110);
  CueDetector detector;
  const auto dets = detect_steady(detector, img);
  const Detection* d = best_of(dets, "Drum");
  ASSERT_NE(d, nullptr);
  EXPECT_GT(iou(d->box, cv::Rect2f(drum)), 0.6);
  EXPECT_GT(d->score, 0.7F);
}

TEST(CueDetector, FindsAnOrangeDiamondSign) {
  cv::Mat img = road_scene();
  const cv::Rect sign = draw_diamond(img, 600, 190, 40);
  CueDetector detector;
  const auto dets = detect_steady(detector, img);
  const Detection* d = best_of(dets, "Temporary Traffic Control Sign");
  ASSERT_NE(d, nullptr);
  EXPECT_GT(iou(d->box, cv::Rect2f(sign)), 0.6);
  EXPECT_GT(d->score, 0.7F);
}

TEST(CueDetector, NewObjectsScoreLowerUntilTheyPersist) {
  cv::Mat img = road_scene();
  draw_cone(img, 520, 360, 90);
  CueDetector detector;
  const auto first = detect_steady(detector, img, 1);
  const auto steady = detect_steady(detector, img, 3);
  const Detection* d1 = best_of(first, "Cone");
  const Detection* d3 = best_of(steady, "Cone");
  ASSERT_NE(d3, nullptr);
  if (d1) {
    EXPECT_LT(d1->score, d3->score * 0.6F);
  }
  detector.reset();
  const auto again = detect_steady(detector, img, 1);
  const Detection* d4 = best_of(again, "Cone");
  if (d4) {
    EXPECT_LT(d4->score, d3->score * 0.6F);
  }
}

// A device missed for a frame is still reported at its last box, marked as coasted, and a perception trace
// keeps the mark (the speed stage must not take that box for where a sign is now).
TEST(CueDetector, AMissedDeviceIsReportedAsCoasted) {
  cv::Mat img = road_scene();
  const cv::Mat empty = img.clone();
  draw_cone(img, 520, 360, 90);
  CueDetector detector;
  const auto seen = detect_steady(detector, img);
  const Detection* d = best_of(seen, "Cone");
  ASSERT_NE(d, nullptr);
  EXPECT_FALSE(d->coasted);
  const auto missed = detector.detect(empty);
  ASSERT_TRUE(missed);
  const Detection* c = best_of(*missed, "Cone");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->coasted);
  EXPECT_EQ(c->box, d->box);

  auto replayed = parse_perception_line(format_perception_line({7, 0.2, *missed, std::nullopt}), "trace:1");
  ASSERT_TRUE(replayed) << replayed.error().message;
  const Detection* r = best_of(replayed->detections, "Cone");
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->coasted);
  auto bad = parse_perception_line(
      R"({"frame":1,"time_sec":0.1,"detections":[{"class":"Cone","score":0.5,"box":[0,0,1,1],"coasted":1}]})",
      "trace:2");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("trace:2: detections[0]: \"coasted\" must be true or false"),
            std::string::npos)
      << bad.error().message;
}

TEST(CueDetector, RejectsARedCarWithTailLights) {
  cv::Mat img = road_scene();
  cv::rectangle(img, {300, 230, 160, 90}, cv::Scalar(30, 30, 190), cv::FILLED);  // red body
  cv::rectangle(img, {320, 320, 30, 25}, cv::Scalar(20, 20, 20), cv::FILLED);    // wheels
  cv::rectangle(img, {410, 320, 30, 25}, cv::Scalar(20, 20, 20), cv::FILLED);
  cv::rectangle(img, {305, 260, 18, 10}, cv::Scalar(20, 20, 255), cv::FILLED);  // tail lights
  cv::rectangle(img, {437, 260, 18, 10}, cv::Scalar(20, 20, 255), cv::FILLED);
  CueDetector detector;
  EXPECT_LT(c_yolo(detect_steady(detector, img)), 0.1);
}

// Two red cars side by side on sunlit (pale) asphalt, each with a pale rear window between body and trunk:
// the banded pattern of a drum, and the pair as wide as a barricade.
TEST(CueDetector, TwoRedCarsSideBySideAreNeitherDrumsNorABarricade) {
  cv::Mat img = road_scene();
  cv::rectangle(img, {0, 203, 722, 203}, cv::Scalar(165, 168, 170), cv::FILLED);  // sunlit asphalt
  for (int x : {250, 400}) {
    cv::rectangle(img, {x, 240, 120, 70}, cv::Scalar(40, 30, 185), cv::FILLED);        // red body (H ~177)
    cv::rectangle(img, {x + 15, 250, 90, 18}, cv::Scalar(200, 200, 205), cv::FILLED);  // pale rear window
  }
  CueDetector detector;
  for (const Detection& d : detect_steady(detector, img)) {
    EXPECT_NE(d.class_name, "Drum") << d.score << " at " << d.box;
    EXPECT_NE(d.class_name, "Barricade") << d.score << " at " << d.box;
  }
}

TEST(CueDetector, RejectsABrickFacadeAndATrafficLight) {
  cv::Mat img = road_scene();
  // Brick: rows of red-brown bricks with mortar, over the upper left of the frame and down to the kerb.
  for (int y = 0; y < 240; y += 12)
    for (int x = ((y / 12) % 2) * 15; x < 300; x += 30)
      cv::rectangle(img, {x, y, 27, 10}, cv::Scalar(60, 80, 170), cv::FILLED);
  // Traffic light: dark housing with red, amber and green lamps, above the horizon.
  cv::rectangle(img, {500, 60, 24, 66}, cv::Scalar(25, 25, 25), cv::FILLED);
  cv::circle(img, {512, 72}, 8, cv::Scalar(30, 30, 255), cv::FILLED);
  cv::circle(img, {512, 93}, 8, cv::Scalar(0, 170, 255), cv::FILLED);
  cv::circle(img, {512, 114}, 8, cv::Scalar(80, 255, 80), cv::FILLED);
  CueDetector detector;
  EXPECT_LT(c_yolo(detect_steady(detector, img)), 0.1);
}

TEST(CueDetector, DarkFramesAreEnhancedAndFlaggedNight) {
  cv::Mat img = road_scene();
  const cv::Rect cone = draw_cone(img, 520, 360, 90);
  cv::Mat dark;
  img.convertTo(dark, CV_8UC3, 0.25);
  cv::Mat noise(dark.size(), CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(3));
  cv::add(dark, noise, dark);
  CueDetector detector;
  const auto dets = detect_steady(detector, dark);
  EXPECT_TRUE(detector.last_frame_night());
  EXPECT_LT(detector.last_mean_v(), 60.0);
  double best_iou = 0;
  for (const Detection& d : dets)
    if (d.class_name == "Cone") best_iou = std::max(best_iou, iou(d.box, cv::Rect2f(cone)));
  EXPECT_GT(best_iou, 0.5);
  (void)detect_steady(detector, img, 1);
  EXPECT_FALSE(detector.last_frame_night());
}

TEST(CueDetector, RejectsBadInputAndBadConfig) {
  CueDetector detector;
  EXPECT_FALSE(detector.detect(cv::Mat()).has_value());
  EXPECT_FALSE(detector.detect(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0))).has_value());
  CueDetectorConfig bad;
  bad.orange_h_hi = 175;
  EXPECT_FALSE(CueDetector::create(bad).has_value());
  EXPECT_TRUE(CueDetector::create(CueDetectorConfig{}).has_value());
}

TEST(CueDetector, FactoryUsesTheDetectorCueSection) {
  // The YAML section must reach the detector the pipeline builds, not only the Config struct.
  auto config = parse_config("detector:\n  cue:\n    process_width: 480\n    min_score: 0.35\n", "t.yaml");
  ASSERT_TRUE(config) << config.error().message;
  auto detector = make_detector(*config);
  ASSERT_TRUE(detector) << detector.error().message;
  const auto* cue = dynamic_cast<const CueDetector*>(detector->get());
  ASSERT_NE(cue, nullptr);
  EXPECT_EQ(cue->config().process_width, 480);
  EXPECT_DOUBLE_EQ(cue->config().min_score, 0.35);
}

namespace {
std::vector<cv::Mat> read_frames(const std::string& path, int first, int count) {
  std::vector<cv::Mat> frames;
  cv::VideoCapture cap(path);
  cv::Mat f;
  for (int i = 0; i < first + count && cap.read(f); ++i)
    if (i >= first) frames.push_back(f.clone());
  return frames;
}
}  // namespace

TEST(CueDetectorReal, ConesAlongsideInSanFrancisco) {
  const std::string clip = std::string(WORKZONE_SHARED_DIR) + "/data/clips/san_francisco.mp4";
  if (!std::filesystem::exists(clip)) GTEST_SKIP() << "../shared absent: " << clip;
  CueDetector detector;
  std::vector<Detection> dets;
  for (const cv::Mat& f : read_frames(clip, 232, 9)) dets = *detector.detect(f);
  const Detection* cone = best_of(dets, "Cone");
  ASSERT_NE(cone, nullptr);
  EXPECT_GT(cone->score, 0.6F);
}

TEST(CueDetectorReal, PlainFreewayStaysBelowApproach) {
  const std::string clip = std::string(WORKZONE_SHARED_DIR) + "/data/negatives/solidWhiteRight.mp4";
  if (!std::filesystem::exists(clip)) GTEST_SKIP() << "../shared absent: " << clip;
  CueDetector detector;
  for (const cv::Mat& f : read_frames(clip, 0, 60)) EXPECT_LT(c_yolo(*detector.detect(f)), 0.3);
}
