// The learned crop verifier: the shipped model, its card, the crop geometry and the per-track cache.
#include "workzone/verify/crop_verifier.hpp"

#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "workzone/config/config.hpp"
#include "workzone/detect/cue_detector.hpp"
#include "workzone/synth/render.hpp"
#include "workzone/synth/scenario.hpp"
#include "workzone/verify/verifier_factory.hpp"

namespace workzone {
namespace {
namespace fs = std::filesystem;

std::shared_ptr<InferenceRuntime> runtime() {
  static std::shared_ptr<InferenceRuntime> rt = [] {
    auto r = InferenceRuntime::create();
    return r ? *r : nullptr;
  }();
  return rt;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() /
      ("wz_cropv_" + name + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
       std::to_string(reinterpret_cast<std::uintptr_t>(&name) % 100000));
  fs::create_directories(d);
  return d;
}

std::unique_ptr<CropVerifier> shipped(CropVerifierConfig config = {}) {
  auto v = CropVerifier::create(runtime(), config);
  EXPECT_TRUE(v) << (v ? "" : v.error().message);
  return v ? std::move(*v) : nullptr;
}

TEST(CropVerifier, CropIsTheDocumentedSquare) {
  // A frame whose pixels encode their own coordinates: the crop must be the square the rule names.
  cv::Mat frame(200, 300, CV_8UC3);
  for (int y = 0; y < frame.rows; ++y)
    for (int x = 0; x < frame.cols; ++x)
      frame.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(x % 256), static_cast<uchar>(y), 7);
  CropVerifierCard card;
  card.input = 24;
  // Box 40 x 80 at (100, 50): side 1.25 * 80 = 100, centred on (120, 90) -> [70, 170) x [40, 140).
  const cv::Mat crop = crop_square(frame, cv::Rect2f(100, 50, 40, 80), card);
  ASSERT_EQ(crop.size(), cv::Size(24, 24));
  cv::Mat expected;
  cv::resize(frame(cv::Rect(70, 40, 100, 100)), expected, cv::Size(24, 24), 0, 0, cv::INTER_AREA);
  EXPECT_EQ(cv::norm(crop, expected, cv::NORM_INF), 0.0);
  // At the frame edge the square is filled with the card's grey where it leaves the frame.
  const cv::Mat edge = crop_square(frame, cv::Rect2f(0, 0, 10, 10), card);
  EXPECT_EQ(edge.at<cv::Vec3b>(0, 0), cv::Vec3b(114, 114, 114));
  // A tiny box still gets min_side (8 px) of context, enlarged with INTER_LINEAR.
  const cv::Mat tiny = crop_square(frame, cv::Rect2f(150, 100, 2, 3), card);
  EXPECT_EQ(tiny.size(), cv::Size(24, 24));
}

TEST(CropVerifier, FeaturesAreSizeAspectRowsScoreAndProposalClass) {
  CropVerifierCard card;
  card.proposal_classes = {"Cone", "Drum", "Worker"};
  const auto f =
      proposal_features(Detection{"Drum", 0.37F, cv::Rect2f(10, 100, 20, 40)}, cv::Size(400, 200), card);
  ASSERT_EQ(f.size(), 8U);
  EXPECT_FLOAT_EQ(f[0], 40.0F / 200.0F);
  EXPECT_FLOAT_EQ(f[1], static_cast<float>(std::log(2.0)));
  EXPECT_FLOAT_EQ(f[2], 120.0F / 200.0F);
  EXPECT_FLOAT_EQ(f[3], 140.0F / 200.0F);
  EXPECT_FLOAT_EQ(f[4], 0.37F);
  EXPECT_EQ(std::vector<float>(f.begin() + 5, f.end()), (std::vector<float>{0.0F, 1.0F, 0.0F}));
  // A class the card does not list is all zeros.
  const auto other =
      proposal_features(Detection{"Police Vehicle", 0.5F, cv::Rect2f(0, 0, 5, 5)}, cv::Size(400, 200), card);
  EXPECT_EQ(std::vector<float>(other.begin() + 5, other.end()), (std::vector<float>{0.0F, 0.0F, 0.0F}));
}

TEST(CropVerifier, CardErrorsNameTheFile) {
  const fs::path d = temp_dir("card");
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(d / name) << text;
    return (d / name).string();
  };
  auto missing = load_crop_verifier_card((d / "none.yaml").string());
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("none.yaml"), std::string::npos);
  auto no_classes = load_crop_verifier_card(write("a.yaml", "input: 24\n"));
  ASSERT_FALSE(no_classes);
  EXPECT_NE(no_classes.error().message.find("a.yaml"), std::string::npos);
  EXPECT_NE(no_classes.error().message.find("classes"), std::string::npos);
  auto bg_not_first = load_crop_verifier_card(write(
      "b.yaml", "classes:\n  - {name: cone, roadwork: Cone}\n  - {name: background, roadwork: null}\n"));
  ASSERT_FALSE(bg_not_first);
  EXPECT_NE(bg_not_first.error().message.find("background"), std::string::npos);
  auto ok = load_crop_verifier_card(write(
      "c.yaml",
      "input: 24\nclasses:\n  - {name: background, roadwork: null}\n  - {name: cone, roadwork: Cone}\n"));
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->classes.size(), 2U);
  EXPECT_EQ(ok->classes[1].roadwork, "Cone");
}

TEST(CropVerifier, ShippedModelLoadsWithItsCard) {
  auto v = shipped();
  ASSERT_TRUE(v);
  EXPECT_EQ(v->name(), "onnx:crop_verifier.onnx");
  ASSERT_GE(v->card().classes.size(), 8U);
  EXPECT_EQ(v->card().classes[0].name, "background");
  EXPECT_EQ(v->card().classes[1].roadwork, "Cone");
}

TEST(CropVerifier, MissingModelOrWrongShapeIsOneClearError) {
  CropVerifierConfig c;
  c.model = "/nonexistent/dir/model.onnx";
  c.card = (fs::path(default_crop_verifier_dir()) / "crop_verifier.yaml").string();
  auto missing = CropVerifier::create(runtime(), c);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/dir/model.onnx"), std::string::npos);

  // The shipped model with a card that promises another crop size.
  const fs::path d = temp_dir("shape");
  std::ifstream in(c.card);
  std::stringstream text;
  text << in.rdbuf();
  std::string card = text.str();
  card.replace(card.find("input: 24"), 9, "input: 32");
  std::ofstream(d / "wrong.yaml") << card;
  CropVerifierConfig w;
  w.card = (d / "wrong.yaml").string();
  auto wrong = CropVerifier::create(runtime(), w);
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("crop_verifier.onnx"), std::string::npos);
  EXPECT_NE(wrong.error().message.find("32"), std::string::npos);

  // A card with fewer classes than the model's output (its features as the shipped card's).
  const std::string pc = card.substr(card.find("proposal_classes:"));
  const std::string three =
      "input: 24\n" + pc.substr(0, pc.find('\n') + 1) +
      "classes:\n  - {name: background, roadwork: null}\n  - {name: cone, roadwork: Cone}\n"
      "  - {name: drum, roadwork: Drum}\n";
  std::ofstream(d / "three.yaml") << three;
  w.card = (d / "three.yaml").string();
  auto classes = CropVerifier::create(runtime(), w);
  ASSERT_FALSE(classes);
  EXPECT_NE(classes.error().message.find("output"), std::string::npos) << classes.error().message;
  // A card without the proposal-class features the model takes.
  const std::string bare =
      "input: 24\nclasses:\n  - {name: background, roadwork: null}\n  - {name: cone, roadwork: Cone}\n";
  std::ofstream(d / "bare.yaml") << bare;
  w.card = (d / "bare.yaml").string();
  auto features = CropVerifier::create(runtime(), w);
  ASSERT_FALSE(features);
  EXPECT_NE(features.error().message.find("feature input"), std::string::npos) << features.error().message;
}

/// Rendered cones of a drive the model never saw, and background squares that touch no object.
struct RenderedCrops {
  std::vector<std::pair<cv::Mat, cv::Rect2f>> cones, background;
};

const RenderedCrops& render_crops() {
  static const RenderedCrops crops = [] {
    RenderedCrops out;
    auto cfg = synth::scenario_preset("default", 4242);
    EXPECT_TRUE(cfg);
    const synth::Scenario scenario = synth::build_scenario(*cfg);
    const synth::Camera camera = synth::Camera::for_size(960, 540);
    synth::Renderer renderer(scenario, camera, synth::RenderConfig{});
    std::mt19937 rng(7);
    cv::Mat frame;
    for (double t = 0.0; t < cfg->duration_s && out.cones.size() < 40; t += 0.5) {
      renderer.render(t, frame);
      const double z = scenario.config.speed_mps * t;
      std::vector<cv::Rect2d> boxes;
      for (const auto& o : scenario.objects) {
        const auto b = synth::label_box(camera, o, z, t);
        if (!b) continue;
        boxes.push_back(*b);
        const bool inside = b->x >= 0 && b->y >= 0 && b->br().x <= 960 && b->br().y <= 540;
        if (o.kind == synth::ObjectKind::kCone && inside && b->height >= 18 && b->height <= 80)
          out.cones.emplace_back(frame.clone(), cv::Rect2f(*b));
      }
      for (int k = 0; k < 2; ++k) {
        const float h = std::uniform_real_distribution<float>(14, 50)(rng);
        const float w = h * std::uniform_real_distribution<float>(0.5F, 1.5F)(rng);
        const cv::Rect2f r(std::uniform_real_distribution<float>(0, 960 - w)(rng),
                           std::uniform_real_distribution<float>(120, 540 - h)(rng), w, h);
        bool clear = true;
        for (const auto& b : boxes)
          clear = clear &&
                  (cv::Rect2d(r) & cv::Rect2d(b.x - 10, b.y - 10, b.width + 20, b.height + 20)).area() == 0;
        if (clear) out.background.emplace_back(frame.clone(), r);
      }
    }
    return out;
  }();
  return crops;
}

TEST(CropVerifier, ShippedModelTellsRenderedConesFromBackground) {
  const RenderedCrops& crops = render_crops();
  ASSERT_GE(crops.cones.size(), 20U);
  ASSERT_GE(crops.background.size(), 20U);
  int cones_ok = 0, background_ok = 0;
  for (const auto& [frame, box] : crops.cones) {
    auto v = shipped();  // a fresh verifier per crop: no track carries over
    auto d = v->step(frame, {Detection{"Cone", 0.3F, box}}, 0.0);
    ASSERT_TRUE(d) << d.error().message;
    cones_ok += d->size() == 1 && (*d)[0].class_name == "Cone";
  }
  for (const auto& [frame, box] : crops.background) {
    auto v = shipped();
    auto d = v->step(frame, {Detection{"Cone", 0.3F, box}}, 0.0);
    ASSERT_TRUE(d) << d.error().message;
    background_ok += d->empty();
  }
  EXPECT_GE(cones_ok, static_cast<int>(0.9 * static_cast<double>(crops.cones.size())))
      << cones_ok << " of " << crops.cones.size() << " rendered cones verified as cones";
  EXPECT_GE(background_ok, static_cast<int>(0.9 * static_cast<double>(crops.background.size())))
      << background_ok << " of " << crops.background.size() << " background squares rejected";
}

TEST(CropVerifier, TrackReusesItsClassificationUntilReverifyOrRegrow) {
  const RenderedCrops& crops = render_crops();
  ASSERT_FALSE(crops.cones.empty());
  const auto& [frame, box] = crops.cones.front();
  CropVerifierConfig c;
  c.min_probability = 0.0;
  c.reverify_s = 0.5;
  c.regrow_ratio = 1.3;
  auto v = shipped(c);
  ASSERT_TRUE(v);
  const std::vector<Detection> one{Detection{"Cone", 0.3F, box}};
  ASSERT_TRUE(v->step(frame, one, 0.0));
  EXPECT_EQ(v->stats().classified, 1);
  ASSERT_TRUE(v->step(frame, one, 0.49));  // within reverify_s: the track's result is reused
  EXPECT_EQ(v->stats().classified, 1);
  ASSERT_TRUE(v->step(frame, one, 0.5));  // reverify_s reached: classified again
  EXPECT_EQ(v->stats().classified, 2);
  cv::Rect2f grown = box;
  grown.height *= 1.29F;  // within regrow_ratio of the last classified height: reused
  ASSERT_TRUE(v->step(frame, {Detection{"Cone", 0.3F, grown}}, 0.6));
  EXPECT_EQ(v->stats().classified, 2);
  grown.height = box.height * 1.35F;  // beyond it: classified again
  ASSERT_TRUE(v->step(frame, {Detection{"Cone", 0.3F, grown}}, 0.7));
  EXPECT_EQ(v->stats().classified, 3);
  EXPECT_EQ(v->stats().proposals, 5);
}

TEST(CropVerifier, ScoreIsTheClassProbabilityAndTheOperatingPointIsInclusive) {
  const RenderedCrops& crops = render_crops();
  ASSERT_FALSE(crops.cones.empty());
  const auto& [frame, box] = crops.cones.front();
  CropVerifierConfig c;
  c.min_probability = 0.0;
  auto first = shipped(c)->step(frame, {Detection{"Drum", 0.9F, box}}, 0.0);
  ASSERT_TRUE(first);
  ASSERT_EQ(first->size(), 1U);
  const float p = (*first)[0].score;
  EXPECT_EQ((*first)[0].class_name, "Cone");  // the verifier's class, not the proposer's
  EXPECT_GT(p, 0.0F);
  EXPECT_LE(p, 1.0F);
  c.min_probability = p;  // exactly the probability: kept
  auto kept = shipped(c)->step(frame, {Detection{"Drum", 0.9F, box}}, 0.0);
  ASSERT_TRUE(kept);
  EXPECT_EQ(kept->size(), 1U);
  c.min_probability = std::nextafter(static_cast<double>(p), 2.0);  // just above: dropped
  auto dropped = shipped(c)->step(frame, {Detection{"Drum", 0.9F, box}}, 0.0);
  ASSERT_TRUE(dropped);
  EXPECT_TRUE(dropped->empty());
}

TEST(CropVerifier, RegulatorySignProposalsPassThrough) {
  const RenderedCrops& crops = render_crops();
  ASSERT_FALSE(crops.background.empty());
  const auto& [frame, box] = crops.background.front();
  auto v = shipped();
  const Detection sign{kRegulatorySignClass, 0.42F, box};
  auto d = v->step(frame, {sign}, 0.0);
  ASSERT_TRUE(d);
  ASSERT_EQ(d->size(), 1U);
  EXPECT_EQ((*d)[0].class_name, kRegulatorySignClass);
  EXPECT_FLOAT_EQ((*d)[0].score, 0.42F);
  EXPECT_EQ(v->stats().classified, 0);
}

TEST(CropVerifier, AutoRunsWithTheCueDetectorOnly) {
  Config c;
  EXPECT_EQ(resolve_crop_verifier(c), kCropVerifierOnnx);
  EXPECT_EQ(resolve_crop_verifier(c, /*replaying_perception=*/true), kCropVerifierNone);
  c.detector.model = "yolo.onnx";
  EXPECT_EQ(resolve_crop_verifier(c), kCropVerifierNone);
  c.crop_verifier.type = kCropVerifierOnnx;
  EXPECT_EQ(resolve_crop_verifier(c), kCropVerifierOnnx);
}

}  // namespace
}  // namespace workzone
