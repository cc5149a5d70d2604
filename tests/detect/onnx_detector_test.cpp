// The ONNX detector on fixture models made by tools/fixtures/detector.py (known anchors).
#include <filesystem>

#include <gtest/gtest.h>

#include "workzone/detect/onnx_detector.hpp"
#include "workzone/detect/roadwork_classes.hpp"
#include "workzone/detect/yolo_decode.hpp"

namespace workzone {
namespace {

const std::string kFixtures = WORKZONE_FIXTURE_DIR;

DetectorConfig fixture_config(const std::string& model) {
  DetectorConfig c;
  c.kind = "onnx";
  c.model = kFixtures + "/" + model;
  c.names = kFixtures + "/detector_names.yaml";
  c.confidence_threshold = 0.25;
  c.iou_threshold = 0.5;
  return c;
}

#ifdef WORKZONE_HAVE_ORT
void expect_fixture_detections(const std::string& model) {
  auto det = make_onnx_detector(fixture_config(model));
  ASSERT_TRUE(det) << det.error().message;
  cv::Mat white(64, 64, CV_8UC3, cv::Scalar(255, 255, 255));
  auto out = (*det)->detect(white);
  ASSERT_TRUE(out) << out.error().message;
  ASSERT_EQ(out->size(), 2U);                 // anchor 1 suppressed by NMS, anchor 3 below threshold
  EXPECT_EQ((*out)[0].class_name, "Worker");  // mean of a white image is 1.0
  EXPECT_NEAR((*out)[0].score, 1.0, 1e-5);
  EXPECT_NEAR((*out)[0].box.x, 36.0, 1e-4);
  EXPECT_NEAR((*out)[0].box.width, 8.0, 1e-4);
  EXPECT_EQ((*out)[1].class_name, "Cone");
  EXPECT_NEAR((*out)[1].score, 0.9, 1e-5);
  EXPECT_NEAR((*out)[1].box.x, 15.0, 1e-4);
  EXPECT_NEAR((*out)[1].box.y, 16.0, 1e-4);
  EXPECT_NEAR((*out)[1].box.width, 10.0, 1e-4);
  EXPECT_NEAR((*out)[1].box.height, 16.0, 1e-4);

  // The image flows through the model: a grey image (mean ~0.5) gives the Worker ~0.5.
  cv::Mat grey(64, 64, CV_8UC3, cv::Scalar(128, 128, 128));
  auto out2 = (*det)->detect(grey);
  ASSERT_TRUE(out2);
  ASSERT_EQ(out2->size(), 2U);
  EXPECT_EQ((*out2)[0].class_name, "Cone");
  EXPECT_NEAR((*out2)[1].score, 128.0 / 255.0, 1e-4);
}

TEST(OnnxDetector, DecodesYolov8Layout) { expect_fixture_detections("detector_v8.onnx"); }
TEST(OnnxDetector, DecodesYolov5Layout) { expect_fixture_detections("detector_v5.onnx"); }

TEST(OnnxDetector, MapsBoxesBackToNativeResolution) {
  auto det = make_onnx_detector(fixture_config("detector_v8.onnx"));
  ASSERT_TRUE(det) << det.error().message;
  // 128x64 native -> scale 0.5 into 64x64 with 16 px of padding top and bottom.
  cv::Mat wide(64, 128, CV_8UC3, cv::Scalar(255, 255, 255));
  auto out = (*det)->detect(wide);
  ASSERT_TRUE(out) << out.error().message;
  const auto cone =
      std::find_if(out->begin(), out->end(), [](const Detection& d) { return d.class_name == "Cone"; });
  ASSERT_NE(cone, out->end());
  EXPECT_NEAR(cone->box.x, 30.0, 1e-3);       // (15 - 0) / 0.5
  EXPECT_NEAR(cone->box.y, 0.0, 1e-3);        // (16 - 16) / 0.5
  EXPECT_NEAR(cone->box.height, 32.0, 1e-3);  // 16 / 0.5
}

TEST(OnnxDetector, RefusesOutputThatDoesNotMatchNames) {
  auto det = make_onnx_detector(fixture_config("detector_wrong_output.onnx"));
  ASSERT_FALSE(det);
  const std::string& m = det.error().message;
  EXPECT_NE(m.find("[1, 10, 4]"), std::string::npos) << m;
  EXPECT_NE(m.find("3 class names"), std::string::npos) << m;
  EXPECT_NE(m.find("the model has 6 classes in the YOLOv8/11/12 layout"), std::string::npos) << m;
  EXPECT_EQ(m.find("-1"), std::string::npos) << "a negative class count fits no layout: " << m;
}

TEST(YoloLayout, ShapeErrorNamesOnlyTheClassCountsALayoutCanGive) {
  auto both = resolve_layout({1, 52, 85}, 3);  // 48 classes as v8, 80 as v5
  ASSERT_FALSE(both);
  EXPECT_NE(
      both.error().message.find("48 classes in the YOLOv8/11/12 layout or 80 classes in the YOLOv5 layout"),
      std::string::npos)
      << both.error().message;
  auto neither = resolve_layout({1, 2, 3, 4}, 3);
  ASSERT_FALSE(neither);
  EXPECT_NE(neither.error().message.find("fits neither layout"), std::string::npos)
      << neither.error().message;
  EXPECT_TRUE(resolve_layout({1, 7, 8400}, 3));
  EXPECT_TRUE(resolve_layout({1, 25200, 8}, 3));
}

TEST(OnnxDetector, RefusesNonImageInput) {
  auto det = make_onnx_detector(fixture_config("detector_wrong_input.onnx"));
  ASSERT_FALSE(det);
  EXPECT_NE(det.error().message.find("[1, 1, 64, 64]"), std::string::npos) << det.error().message;
}

TEST(OnnxDetector, DefaultNamesDoNotFitFixture) {
  auto config = fixture_config("detector_v8.onnx");
  config.names.clear();
  auto det = make_onnx_detector(config);
  ASSERT_FALSE(det);
  EXPECT_NE(det.error().message.find("48 class names"), std::string::npos) << det.error().message;
}
#endif

TEST(OnnxDetector, MissingModelIsAClearError) {
  auto det = make_onnx_detector(fixture_config("no_such_model.onnx"));
  ASSERT_FALSE(det);
  EXPECT_NE(det.error().message.find("no_such_model.onnx"), std::string::npos) << det.error().message;
}

TEST(RoadworkClasses, FortyEightInTrainingOrder) {
  const auto& names = roadwork_class_names();
  ASSERT_EQ(names.size(), 48U);
  EXPECT_EQ(names[0], "Police Officer");
  EXPECT_EQ(names[2], "Cone");
  EXPECT_EQ(names[14], "Temporary Traffic Control Message Board");
  EXPECT_EQ(names[16], "Temporary Traffic Control Sign: left arrow");
  EXPECT_EQ(names[27], "Temporary Traffic Control Sign: flagger");
  EXPECT_EQ(names[47], "Temporary Traffic Control Sign: up arrow / stop sign");
}

TEST(YoloDecode, ClassWiseNmsKeepsOverlappingBoxesOfDifferentClasses) {
  std::vector<Detection> dets = {{"Cone", 0.9F, {0, 0, 10, 10}},
                                 {"Drum", 0.8F, {0, 0, 10, 10}},
                                 {"Cone", 0.7F, {1, 1, 10, 10}},
                                 {"Cone", 0.6F, {30, 30, 5, 5}}};
  auto kept = class_wise_nms(dets, 0.5F);
  ASSERT_EQ(kept.size(), 3U);
  EXPECT_FLOAT_EQ(kept[0].score, 0.9F);
  EXPECT_EQ(kept[1].class_name, "Drum");
  EXPECT_FLOAT_EQ(kept[2].score, 0.6F);
}

TEST(YoloDecode, LetterboxGeometry) {
  cv::Mat img(406, 722, CV_8UC3, cv::Scalar(0, 0, 0)), out;
  Letterbox lb = letterbox(img, cv::Size(640, 640), out);
  EXPECT_EQ(out.size(), cv::Size(640, 640));
  EXPECT_NEAR(lb.scale, 640.0 / 722.0, 1e-12);
  EXPECT_EQ(lb.pad_x, 0.0);
  EXPECT_EQ(lb.pad_y, 140.0);  // (640 - 360) / 2
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(114, 114, 114));
  EXPECT_EQ(out.at<cv::Vec3b>(320, 320), cv::Vec3b(0, 0, 0));
  auto native = lb.to_native(cv::Rect2f(64, 140 + 64, 64, 64), img.size());
  EXPECT_NEAR(native.x, 64 * 722.0 / 640.0, 1e-3);
  EXPECT_NEAR(native.y, 64 * 722.0 / 640.0, 1e-3);
}

}  // namespace
}  // namespace workzone
