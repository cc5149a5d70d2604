// The CLIP verifier on the fixture encoder of tools/fixtures/clip.py: embedding = (per-channel mean of the
// CLIP-normalised input) @ PROJECTION, so a solid-colour frame's cosines are computed here by hand.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "workzone/verify/clip_verifier.hpp"

namespace workzone {
namespace {
namespace fs = std::filesystem;

const std::string kFixtures = WORKZONE_FIXTURE_DIR;

// Same numbers as tools/fixtures/clip.py.
const double kProjection[3][8] = {
    {1.0, 0.5, -0.25, 0.0, 2.0, -1.0, 0.3, 0.1},
    {-0.5, 1.0, 0.75, 0.2, 0.0, 0.5, -0.6, 0.4},
    {0.25, -0.5, 1.0, -0.8, 0.5, 0.0, 0.9, -0.2},
};
const std::vector<std::vector<double>> kPositive = {{1.0, 0.0, 0.5, 0.0, 2.0, -1.0, 0.0, 0.0},
                                                    {0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5}};
const std::vector<std::vector<double>> kNegative = {{0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 1.0, 0.0},
                                                    {-1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0}};

std::vector<double> unit(std::vector<double> v) {
  double n = 0;
  for (double x : v) n += x * x;
  for (double& x : v) x /= std::sqrt(n);
  return v;
}

std::vector<double> side(const std::vector<std::vector<double>>& prompts) {
  std::vector<double> m(8, 0.0);
  for (const auto& p : prompts) {
    const auto u = unit(p);
    for (int i = 0; i < 8; ++i) m[i] += u[i];
  }
  return unit(m);
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// Hand computation for a solid frame of colour (r, g, b).
std::pair<double, double> expected_cosines(double r, double g, double b) {
  const double mean[3] = {0.48145466, 0.4578275, 0.40821073};
  const double stdv[3] = {0.26862954, 0.26130258, 0.27577711};
  const double rgb[3] = {r, g, b};
  std::vector<double> e(8, 0.0);
  for (int c = 0; c < 3; ++c) {
    const double x = (rgb[c] / 255.0 - mean[c]) / stdv[c];
    for (int j = 0; j < 8; ++j) e[j] += x * kProjection[c][j];
  }
  e = unit(e);
  return {dot(e, side(kPositive)), dot(e, side(kNegative))};
}

ClipVerifierConfig fixture_config(const std::string& score = kClipScoreSigmoidDiff) {
  ClipVerifierConfig c;
  c.image_encoder = kFixtures + "/clip_encoder.onnx";
  c.text_embeddings = kFixtures + "/clip_text_embeddings.json";
  c.score = score;
  return c;
}

std::shared_ptr<InferenceRuntime> runtime() {
  auto rt = InferenceRuntime::create();
  return rt ? *rt : nullptr;
}

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("workzone_verify_test_" + std::to_string(getpid()));
  fs::create_directories(p);
  return p / name;
}

TEST(ClipScore, Formulas) {
  ClipVerifierConfig c;
  c.score = kClipScoreCosine;
  EXPECT_DOUBLE_EQ(clip_score(c, 0.3, 0.9), 0.3);   // the paper's C_CLIP: cosine to the positive prompt
  EXPECT_DOUBLE_EQ(clip_score(c, -0.2, 0.0), 0.0);  // clamped into [0, 1]
  c.score = kClipScoreSigmoidDiff;
  c.k = 3.0;
  EXPECT_NEAR(clip_score(c, 0.28, 0.21), 1.0 / (1.0 + std::exp(-0.21)), 1e-15);  // 0.552308
  EXPECT_NEAR(clip_score(c, 0.28, 0.21), 0.5523079, 1e-6);
  EXPECT_DOUBLE_EQ(clip_score(c, 0.25, 0.25), 0.5);
}

TEST(TextEmbeddings, AveragesUnitPromptEmbeddingsAndRenormalises) {
  auto t = load_text_embeddings(kFixtures + "/clip_text_embeddings.json");
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_EQ(t->dim, 8);
  ASSERT_EQ(t->positive_prompts.size(), 2U);
  EXPECT_EQ(t->positive_prompts[0], "fixture work zone A");
  const auto p = side(kPositive);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(t->positive[i], p[i], 1e-12) << i;
  // (1, 0, .5, 0, 2, -1, 0, 0) / 2.5 + (0, 1, 0, 0, 1, 0, 0, .5) / 1.5, renormalised: first entry 0.2284161.
  EXPECT_NEAR(t->positive[0], 0.2284160963, 1e-9);
  EXPECT_NEAR(t->negative[0], -0.5, 1e-12);
  EXPECT_NEAR(t->negative[2], 0.4082482905, 1e-9);
}

TEST(TextEmbeddings, ClearErrors) {
  const auto bad = [](const std::string& name, const std::string& text) {
    const fs::path p = scratch(name);
    std::ofstream(p) << text;
    auto t = load_text_embeddings(p.string());
    EXPECT_FALSE(t) << name;
    return t ? std::string() : t.error().message;
  };
  std::string m = bad("broken.json", "{\"dim\": 8, \"positive\": [");
  EXPECT_NE(m.find("broken.json: malformed JSON"), std::string::npos) << m;
  m = bad("nodim.json", "{\"positive\": []}");
  EXPECT_NE(m.find("\"dim\" must be a positive integer"), std::string::npos) << m;
  m = bad("short.json", R"({"dim": 4, "positive": [{"prompt": "cones", "embedding": [1, 2, 3]}]})");
  EXPECT_NE(m.find("short.json: positive[0] (\"cones\") has 3 numbers, but dim is 4"), std::string::npos)
      << m;
  m = bad("nopos.json", R"({"dim": 2, "negative": [{"prompt": "road", "embedding": [1, 0]}]})");
  EXPECT_NE(m.find("\"positive\" is missing"), std::string::npos) << m;
  m = bad("zero.json", R"({"dim": 2, "positive": [{"prompt": "z", "embedding": [0, 0]}]})");
  EXPECT_NE(m.find("zero vector"), std::string::npos) << m;
  auto missing = load_text_embeddings("/nonexistent/embeddings.json");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/embeddings.json: text-embeddings file not found"),
            std::string::npos);
}

#ifdef WORKZONE_HAVE_ORT
TEST(ClipVerifier, CosinesOfASolidFrameMatchTheHandComputation) {
  auto v = ClipVerifier::create(runtime(), fixture_config());
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_EQ((*v)->name(), "clip");
  // BGR (180, 90, 150) = RGB (150, 90, 180); 640x480 goes through the bicubic resize and the crop.
  cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(180, 90, 150));
  auto s = (*v)->scores(frame);
  ASSERT_TRUE(s) << s.error().message;
  const auto [cp, cn] = expected_cosines(150, 90, 180);
  EXPECT_NEAR(s->cos_pos, cp, 1e-5);
  EXPECT_NEAR(s->cos_neg, cn, 1e-5);
  EXPECT_NEAR(s->cos_pos, 0.457885733, 1e-5);  // numpy, same formula
  EXPECT_NEAR(s->cos_neg, 0.182968877, 1e-5);
  // sigmoid(3 * (0.457886 - 0.182969)) = 0.695244
  EXPECT_NEAR(s->score, 1.0 / (1.0 + std::exp(-3.0 * (cp - cn))), 1e-5);
  EXPECT_NEAR(s->score, 0.695243822, 1e-5);
  auto verified = (*v)->verify(frame, {});
  ASSERT_TRUE(verified);
  EXPECT_NEAR(*verified, 0.695243822, 1e-5);
}

TEST(ClipVerifier, CosineModeIsThePapersScore) {
  auto v = ClipVerifier::create(runtime(), fixture_config(kClipScoreCosine));
  ASSERT_TRUE(v) << v.error().message;
  cv::Mat frame(300, 500, CV_8UC3, cv::Scalar(180, 90, 150));
  auto s = (*v)->verify(frame, {});
  ASSERT_TRUE(s);
  EXPECT_NEAR(*s, 0.457885733, 1e-5);
  // RGB (40, 120, 200): cos_pos = -0.666570, clamped to 0.
  cv::Mat blue(300, 500, CV_8UC3, cv::Scalar(200, 120, 40));
  auto b = (*v)->scores(blue);
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->cos_pos, -0.666570230, 1e-5);
  EXPECT_EQ(b->score, 0.0);
}

TEST(ClipVerifier, KScalesTheDifference) {
  auto config = fixture_config();
  config.k = 5.0;
  auto v = ClipVerifier::create(runtime(), config);
  ASSERT_TRUE(v) << v.error().message;
  cv::Mat frame(224, 224, CV_8UC3, cv::Scalar(128, 128, 128));  // cos 0.543787 vs 0.522054
  auto s = (*v)->scores(frame);
  ASSERT_TRUE(s);
  const auto [cp, cn] = expected_cosines(128, 128, 128);
  EXPECT_NEAR(s->score, 1.0 / (1.0 + std::exp(-5.0 * (cp - cn))), 1e-5);
  EXPECT_NEAR(s->score, 1.0 / (1.0 + std::exp(-5.0 * (0.543787295 - 0.522053556))), 1e-5);
}

TEST(ClipVerifier, RefusesWrongInputShape) {
  auto config = fixture_config();
  config.image_encoder = kFixtures + "/clip_wrong_input.onnx";
  auto v = ClipVerifier::create(runtime(), config);
  ASSERT_FALSE(v);
  const std::string& m = v.error().message;
  EXPECT_NE(m.find("clip_wrong_input.onnx: image encoder input [1, 3, 112, 112] is not [1, 3, 224, 224]"),
            std::string::npos)
      << m;
}

TEST(ClipVerifier, RefusesWrongOutputShape) {
  auto config = fixture_config();
  config.image_encoder = kFixtures + "/clip_wrong_output.onnx";
  auto v = ClipVerifier::create(runtime(), config);
  ASSERT_FALSE(v);
  const std::string& m = v.error().message;
  EXPECT_NE(m.find("clip_wrong_output.onnx: image encoder output [1, 8, 1] is not [1, D]"), std::string::npos)
      << m;
}

TEST(ClipVerifier, RefusesEmbeddingDimMismatch) {
  auto config = fixture_config(kClipScoreCosine);
  config.text_embeddings = kFixtures + "/clip_text_embeddings_dim16.json";
  auto v = ClipVerifier::create(runtime(), config);
  ASSERT_FALSE(v);
  const std::string& m = v.error().message;
  EXPECT_NE(m.find("image encoder outputs D = 8 but"), std::string::npos) << m;
  EXPECT_NE(m.find("clip_text_embeddings_dim16.json has dim 16"), std::string::npos) << m;
}

TEST(ClipVerifier, SigmoidDiffNeedsNegativePrompts) {
  auto config = fixture_config(kClipScoreSigmoidDiff);
  config.text_embeddings = kFixtures + "/clip_text_embeddings_dim16.json";  // no negatives
  auto v = ClipVerifier::create(runtime(), config);
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().message.find("sigmoid_diff needs negative prompts"), std::string::npos)
      << v.error().message;
}
#endif

TEST(ClipVerifier, MissingEncoderNamesTheFile) {
  auto config = fixture_config();
  config.image_encoder = "/nonexistent/encoder.onnx";
  auto v = ClipVerifier::create(runtime(), config);
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().message.find("/nonexistent/encoder.onnx"), std::string::npos) << v.error().message;
}

}  // namespace
}  // namespace workzone
