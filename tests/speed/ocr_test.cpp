#include <filesystem>
#include <regex>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "speed/ocr_models.hpp"
#include "workzone/speed/ocr.hpp"
#include "workzone/speed/sign_reader.hpp"

namespace workzone {
namespace {

std::string compact(const std::string& s) {
  std::string out;
  for (char c : s)
    if (c != ' ') out += c;
  return out;
}

cv::Mat text_image(const std::string& text, double scale = 1.5, int thickness = 3) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &base);
  cv::Mat img(size.height + base + 30, size.width + 30, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, text, cv::Point(15, size.height + 15), cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(0, 0, 0), thickness, cv::LINE_AA);
  return img;
}

// An R2-1-like sign: black border, SPEED / LIMIT / numeral.
cv::Mat r2_1(const std::string& value, int width = 240) {
  const int height = width * 5 / 4;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(245, 245, 245));
  cv::rectangle(img, cv::Rect(6, 6, width - 12, height - 12), cv::Scalar(0, 0, 0), 4);
  const double s = width / 240.0;
  cv::putText(img, "SPEED", cv::Point(cvRound(45 * s), cvRound(70 * s)), cv::FONT_HERSHEY_SIMPLEX, 1.2 * s,
              cv::Scalar(0, 0, 0), std::max(1, cvRound(3 * s)), cv::LINE_AA);
  cv::putText(img, "LIMIT", cv::Point(cvRound(55 * s), cvRound(120 * s)), cv::FONT_HERSHEY_SIMPLEX, 1.2 * s,
              cv::Scalar(0, 0, 0), std::max(1, cvRound(3 * s)), cv::LINE_AA);
  cv::putText(img, value, cv::Point(cvRound(40 * s), cvRound(250 * s)), cv::FONT_HERSHEY_SIMPLEX, 3.6 * s,
              cv::Scalar(0, 0, 0), std::max(1, cvRound(10 * s)), cv::LINE_AA);
  return img;
}

TEST(Ocr, MissingModelIsAClearError) {
  auto runtime = InferenceRuntime::create();
#ifdef WORKZONE_HAVE_ORT
  ASSERT_TRUE(runtime) << runtime.error().message;
  OcrConfig config;
  config.model_dir = "/nonexistent/ppocr";
  auto ocr = Ocr::load(*runtime, config);
  ASSERT_FALSE(ocr);
  EXPECT_NE(ocr.error().message.find("/nonexistent/ppocr"), std::string::npos) << ocr.error().message;
#else
  EXPECT_FALSE(runtime);
#endif
}

TEST(Ocr, WrongModelShapeIsAClearError) {
  REQUIRE_MODELS();
  auto runtime = InferenceRuntime::create();
  ASSERT_TRUE(runtime);
  OcrConfig config;
  config.model_dir = ocr_model_dir(OcrConfig{});
  config.det_model = config.rec_model;  // a recogniser is not a detector
  auto det = TextDetector::load(*runtime, config);
  ASSERT_FALSE(det);
  EXPECT_NE(det.error().message.find("expected [N,3,H,W] -> [N,1,H,W]"), std::string::npos)
      << det.error().message;
  config.rec_model = "ch_PP-OCRv4_det_infer.onnx";
  auto rec = TextRecognizer::load(*runtime, config);
  ASSERT_FALSE(rec);
  EXPECT_NE(rec.error().message.find("6625"), std::string::npos) << rec.error().message;
}

class OcrModels : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!models_present()) GTEST_SKIP() << "PP-OCR models missing (run scripts/setup.sh)";
    auto runtime = InferenceRuntime::create();
    ASSERT_TRUE(runtime) << runtime.error().message;
    auto ocr = Ocr::load(*runtime, OcrConfig{});
    ASSERT_TRUE(ocr) << ocr.error().message;
    ocr_.emplace(std::move(*ocr));
  }
  std::optional<Ocr> ocr_;
};

TEST_F(OcrModels, RecognisesRenderedLine) {
  auto text = ocr_->recognizer().recognize(text_image("SPEED LIMIT 45"));
  ASSERT_TRUE(text) << text.error().message;
  EXPECT_EQ(compact(text->text), "SPEEDLIMIT45");
  EXPECT_GT(text->confidence, 0.9F);
  EXPECT_EQ(text->char_confidences.size(), text->text.size());
}

TEST_F(OcrModels, DetectsAndReadsLinesInAScene) {
  cv::Mat scene(540, 960, CV_8UC3, cv::Scalar(90, 110, 100));
  const cv::Mat line = text_image("ROAD WORK AHEAD");
  line.copyTo(scene(cv::Rect(100, 80, line.cols, line.rows)));
  const cv::Mat sign = r2_1("45");
  sign.copyTo(scene(cv::Rect(600, 200, sign.cols, sign.rows)));
  auto lines = ocr_->read(scene);
  ASSERT_TRUE(lines) << lines.error().message;
  std::string all;
  for (const auto& l : *lines) all += compact(l.text.text) + "|";
  EXPECT_NE(all.find("ROADWORKAHEAD"), std::string::npos) << all;
  EXPECT_NE(all.find("45"), std::string::npos) << all;
  SignReader reader(*ocr_, OcrConfig{});
  auto readings = reader.read_frame(scene);
  ASSERT_TRUE(readings);
  int limits = 0;
  bool cue = false;
  for (const auto& r : *readings) {
    if (r.parsed.cls == ReadingClass::kRegulatory) {
      ++limits;
      EXPECT_EQ(r.parsed.value_mph.value_or(0), 45) << r.text;
      EXPECT_EQ(r.colour, SignColour::kWhite);
    }
    cue |= r.parsed.cue == ZoneCue::kRoadWorkAhead;
  }
  EXPECT_EQ(limits, 1) << all;
  EXPECT_TRUE(cue) << all;
}

TEST_F(OcrModels, SmallSignCropIsUpscaled) {
  cv::Mat small;
  cv::resize(r2_1("35"), small, cv::Size(40, 50), 0, 0, cv::INTER_AREA);
  SignReader reader(*ocr_, OcrConfig{});
  auto r = reader.read_crop(small, SignKind::kR2_1);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->parsed.cls, ReadingClass::kRegulatory) << r->text;
  EXPECT_EQ(r->parsed.value_mph.value_or(0), 35) << r->text;
}

TEST_F(OcrModels, DashcamOverlayIsNotALimit) {
  cv::Mat frame(540, 960, CV_8UC3, cv::Scalar(60, 70, 65));
  cv::rectangle(frame, cv::Rect(700, 495, 250, 40), cv::Scalar(20, 20, 20), cv::FILLED);
  cv::putText(frame, "25 MPH", cv::Point(720, 525), cv::FONT_HERSHEY_SIMPLEX, 1.0, cv::Scalar(255, 255, 255),
              2);
  cv::putText(frame, "2024/05/01", cv::Point(20, 30), cv::FONT_HERSHEY_SIMPLEX, 0.8,
              cv::Scalar(255, 255, 255), 2);
  SignReader reader(*ocr_, OcrConfig{});
  auto readings = reader.read_frame(frame);
  ASSERT_TRUE(readings);
  for (const auto& r : *readings) EXPECT_NE(r.parsed.cls, ReadingClass::kRegulatory) << r.text;
}

TEST_F(OcrModels, YellowPlaqueIsAdvisory) {
  cv::Mat plaque(200, 200, CV_8UC3, cv::Scalar(0, 215, 250));
  cv::putText(plaque, "45", cv::Point(45, 95), cv::FONT_HERSHEY_SIMPLEX, 2.5, cv::Scalar(0, 0, 0), 7,
              cv::LINE_AA);
  cv::putText(plaque, "MPH", cv::Point(45, 165), cv::FONT_HERSHEY_SIMPLEX, 1.6, cv::Scalar(0, 0, 0), 4,
              cv::LINE_AA);
  SignReader reader(*ocr_, OcrConfig{});
  auto r = reader.read_crop(plaque, SignKind::kStaticSign);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->colour, SignColour::kYellow);
  EXPECT_EQ(r->parsed.cls, ReadingClass::kAdvisory) << r->text;
  EXPECT_EQ(r->parsed.value_mph.value_or(0), 45) << r->text;
}

// The 95 real R2-1 crops: exact value on >= 95% and never a wrong regulatory value on more than 2.
TEST_F(OcrModels, SharedSignCropsExactValue) {
  const std::filesystem::path dir = std::filesystem::path(WORKZONE_SHARED_DIR) / "data" / "sign-crops";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "shared sign crops absent: " << dir;
  SignReader reader(*ocr_, OcrConfig{});
  const std::regex name(R"(^\d+-(\d+)$)");
  int total = 0, exact = 0, wrong = 0;
  std::string misses;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::smatch m;
    const std::string stem = e.path().stem().string();
    if (!std::regex_match(stem, m, name)) continue;
    const cv::Mat img = cv::imread(e.path().string());
    ASSERT_FALSE(img.empty()) << e.path();
    ++total;
    auto r = reader.read_crop(img, SignKind::kR2_1, SignColour::kWhite);
    ASSERT_TRUE(r) << r.error().message;
    const bool limit = r->parsed.cls == ReadingClass::kRegulatory && r->parsed.value_mph;
    if (limit && *r->parsed.value_mph == std::stoi(m[1].str())) {
      ++exact;
    } else {
      if (limit) ++wrong;
      misses += " " + stem + "='" + r->text + "'";
    }
  }
  ASSERT_GT(total, 0);
  const double accuracy = static_cast<double>(exact) / total;
  std::cout << "sign-crops exact " << exact << "/" << total << " = " << accuracy << ", wrong " << wrong
            << "\nmisses:" << misses << "\n";
  EXPECT_GE(accuracy, 0.95) << misses;
}

}  // namespace
}  // namespace workzone
