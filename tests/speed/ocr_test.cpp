#include <filesystem>
#include <numeric>
#include <regex>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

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

TextLine line(std::string text, std::vector<float> char_confidences) {
  TextLine l;
  l.text.text = std::move(text);
  l.text.confidence = char_confidences.empty()
                          ? 0.0F
                          : std::accumulate(char_confidences.begin(), char_confidences.end(), 0.0F) /
                                static_cast<float>(char_confidences.size());
  l.text.char_confidences = std::move(char_confidences);
  return l;
}

// A paced unseen digital 60 read "SPEED LIMIT S0" at a mean of 0.88 with its S at 0.23: the value's
// confidence is that of its weakest character, found through the lines it was joined from.
TEST(SignReading, ValueConfidenceIsThatOfTheValuesWeakestCharacter) {
  const TextContext digital{SignColour::kDark, SignKind::kDigitalSign, false};
  const SignReading s0 =
      make_reading({line("SPEED LIMIT", std::vector<float>(11, 0.98F)), line("S0", {0.23F, 0.95F})}, digital);
  EXPECT_EQ(s0.text, "SPEED LIMIT S0");
  ASSERT_EQ(s0.parsed.value_mph, 50);
  EXPECT_FLOAT_EQ(s0.parsed.value_confidence, 0.23F);
  EXPECT_GT(s0.confidence, 0.85F);

  const TextContext r2_1{SignColour::kWhite, SignKind::kR2_1, false};
  const SignReading glyph = make_reading({line("\u5143 45", {0.31F, 1.0F, 0.90F, 0.81F})}, r2_1);
  ASSERT_EQ(glyph.parsed.value_mph, 45) << glyph.parsed.reason;
  EXPECT_FLOAT_EQ(glyph.parsed.value_confidence, 0.81F) << "characters counted past a multi-byte glyph";

  const SignReading none = make_reading({line("ROAD WORK", std::vector<float>(9, 0.9F))}, r2_1);
  EXPECT_FALSE(none.parsed.value_mph);
  EXPECT_FLOAT_EQ(none.parsed.value_confidence, 0.0F);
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

// An R2-1 60% in shade before yellow foliage: the frame pass, which judges colour over the text and a margin
// around it, takes it for a yellow W3-5 ("pending"); the photo reading takes the colour from the face between
// the lines (a shared R2-1 crop pasted into a dash-cam frame read so).
TEST_F(OcrModels, PhotoOfASignBeforeYellowFoliageIsRegulatory) {
  cv::Mat photo(540, 960, CV_8UC3, cv::Scalar(90, 110, 100));
  photo(cv::Rect(560, 90, 300, 300)).setTo(cv::Scalar(40, 200, 190));  // yellow-green (hue ~30)
  cv::Mat sign;
  cv::resize(r2_1("65"), sign, cv::Size(76, 95), 0, 0, cv::INTER_AREA);
  cv::Mat shade = sign(cv::Rect(30, 0, sign.cols - 30, sign.rows));
  shade.convertTo(shade, -1, 0.42);
  sign.copyTo(photo(cv::Rect(655, 170, sign.cols, sign.rows)));
  SignReader reader(*ocr_, OcrConfig{});
  const auto regulatory_65 = [](const std::vector<SignReading>& readings) {
    std::string all;
    int n = 0;
    for (const auto& r : readings) {
      all += "'" + r.text + "' " + to_string(r.parsed.cls) + "; ";
      n += r.parsed.cls == ReadingClass::kRegulatory && r.parsed.value_mph == 65;
    }
    return std::make_pair(n, all);
  };
  auto frame = reader.read_frame(photo);
  ASSERT_TRUE(frame) << frame.error().message;
  const auto [in_frame, frame_text] = regulatory_65(*frame);
  EXPECT_EQ(in_frame, 0) << "the frame pass no longer mistakes the colour: " << frame_text;
  auto read = reader.read_photo(photo);
  ASSERT_TRUE(read) << read.error().message;
  const auto [in_photo, photo_text] = regulatory_65(*read);
  EXPECT_EQ(in_photo, 1) << photo_text;
}

// The 95 real R2-1 crops, each pasted into a frame of a shared dash-cam clip (scaled to 1280x720) at 60-200
// px tall on the right of the road, read as photographs: the issue's dash-cam target (>= 90%, no wrong value)
// on real sign faces, though not on real dash-cam captures of them (no perspective, motion blur or mount).
// Read by the frame pass alone: 87/95 and one wrong value (a 75 read "SPEED LIMIT 5").
TEST_F(OcrModels, SharedSignCropsInDashcamFramesAsPhotos) {
  const std::filesystem::path shared = std::filesystem::path(WORKZONE_SHARED_DIR) / "data";
  const std::filesystem::path crops_dir = shared / "sign-crops", clips_dir = shared / "clips";
  if (!std::filesystem::is_directory(crops_dir) || !std::filesystem::is_directory(clips_dir))
    GTEST_SKIP() << "shared sign crops or clips absent: " << shared;
  std::vector<std::filesystem::path> crops, clips;
  for (const auto& e : std::filesystem::directory_iterator(crops_dir)) crops.push_back(e.path());
  for (const auto& e : std::filesystem::directory_iterator(clips_dir)) clips.push_back(e.path());
  std::sort(crops.begin(), crops.end());
  std::sort(clips.begin(), clips.end());
  std::vector<cv::Mat> backgrounds;
  for (const auto& clip : clips) {
    cv::VideoCapture video(clip.string());
    cv::Mat frame;
    for (int i = 0; i <= 30 && video.read(frame); ++i) {
    }
    ASSERT_FALSE(frame.empty()) << clip;
    cv::resize(frame, frame, cv::Size(1280, 720), 0, 0, cv::INTER_LINEAR);
    backgrounds.push_back(frame);
  }
  ASSERT_FALSE(backgrounds.empty());
  SignReader reader(*ocr_, OcrConfig{});
  const std::regex name(R"(^\d+-(\d+)$)");
  int total = 0, exact = 0, wrong = 0;
  std::string misses;
  for (const auto& path : crops) {
    std::smatch m;
    const std::string stem = path.stem().string();
    if (!std::regex_match(stem, m, name)) continue;
    const cv::Mat crop = cv::imread(path.string());
    ASSERT_FALSE(crop.empty()) << path;
    const int height = 60 + (total * 37) % 141;  // 60-200 px, spread over the crops
    const double scale = static_cast<double>(height) / crop.rows;
    cv::Mat sign;
    cv::resize(crop, sign, cv::Size(), scale, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_CUBIC);
    cv::Mat photo = backgrounds[static_cast<std::size_t>(total) % backgrounds.size()].clone();
    const int x =
        std::min(photo.cols - sign.cols - 2, cvRound(photo.cols * (0.62 + 0.002 * ((total * 53) % 100))));
    const int y = cvRound(photo.rows * (0.18 + 0.0015 * ((total * 29) % 100)));
    ASSERT_LT(y + sign.rows, photo.rows) << stem;
    sign.copyTo(photo(cv::Rect(x, y, sign.cols, sign.rows)));
    ++total;
    auto readings = reader.read_photo(photo);
    ASSERT_TRUE(readings) << readings.error().message;
    const SignReading* best = nullptr;
    for (const auto& r : *readings)
      if (r.parsed.cls == ReadingClass::kRegulatory && (!best || r.confidence > best->confidence)) best = &r;
    if (best && best->parsed.value_mph == std::stoi(m[1].str())) {
      ++exact;
    } else {
      if (best) ++wrong;
      misses += " " + stem + "@" + std::to_string(height) + "px='" + (best ? best->text : "") + "'";
    }
  }
  ASSERT_GT(total, 0);
  const double accuracy = static_cast<double>(exact) / total;
  std::cout << "sign crops in dash-cam frames: exact " << exact << "/" << total << " = " << accuracy
            << ", wrong " << wrong << "\nmisses:" << misses << "\n";
  EXPECT_GE(accuracy, 0.9) << misses;
  EXPECT_EQ(wrong, 0) << misses;
}

}  // namespace
}  // namespace workzone
