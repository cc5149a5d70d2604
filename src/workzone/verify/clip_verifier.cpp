#include "workzone/verify/clip_verifier.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "workzone/core/image_tensor.hpp"

namespace workzone {
namespace {

constexpr int kClipSide = 224;

double norm(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// One side ("positive" / "negative"): mean of the unit prompt embeddings, renormalised.
Status read_side(const nlohmann::json& root, const std::string& path, const char* side, int dim,
                 bool required, std::vector<double>& mean, std::vector<std::string>& prompts) {
  const std::string where = path + ": \"" + side + "\"";
  if (!root.contains(side) || root[side].is_null()) {
    if (required) return fail(where + " is missing (a list of {\"prompt\", \"embedding\"})");
    return {};
  }
  const auto& list = root[side];
  if (!list.is_array()) return fail(where + " must be a list of {\"prompt\", \"embedding\"} objects");
  if (list.empty()) {
    if (required) return fail(where + " lists no prompts");
    return {};
  }
  mean.assign(static_cast<std::size_t>(dim), 0.0);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto& item = list[i];
    const std::string at = path + ": " + side + "[" + std::to_string(i) + "]";
    if (!item.is_object() || !item.contains("embedding") || !item["embedding"].is_array())
      return fail(at + " must be an object with an \"embedding\" list of numbers");
    std::string prompt;
    if (item.contains("prompt")) {
      if (!item["prompt"].is_string()) return fail(at + ": \"prompt\" must be a string");
      prompt = item["prompt"].get<std::string>();
    }
    const auto& e = item["embedding"];
    if (e.size() != static_cast<std::size_t>(dim))
      return fail(at + " (\"" + prompt + "\") has " + std::to_string(e.size()) + " numbers, but dim is " +
                  std::to_string(dim));
    std::vector<double> v(static_cast<std::size_t>(dim));
    for (std::size_t j = 0; j < e.size(); ++j) {
      if (!e[j].is_number() || !std::isfinite(e[j].get<double>()))
        return fail(at + ".embedding[" + std::to_string(j) + "] is not a finite number");
      v[j] = e[j].get<double>();
    }
    const double n = norm(v);
    if (!(n > 0.0)) return fail(at + " (\"" + prompt + "\") is a zero vector");
    for (std::size_t j = 0; j < v.size(); ++j) mean[j] += v[j] / n;
    prompts.push_back(prompt);
  }
  const double n = norm(mean);
  if (!(n > 1e-12))
    return fail(path + ": the " + side + " prompt embeddings cancel out (their mean is zero)");
  for (double& x : mean) x /= n;
  return {};
}

}  // namespace

Result<TextEmbeddings> load_text_embeddings(const std::string& path) {
  if (path.empty()) return fail("verifier.clip.text_embeddings is not set");
  if (!std::filesystem::is_regular_file(path)) return fail(path + ": text-embeddings file not found");
  std::ifstream in(path);
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    return fail(path + ": malformed JSON: " + e.what());
  }
  if (!root.is_object())
    return fail(path + ": expected a JSON object with \"dim\", \"positive\", \"negative\"");
  if (!root.contains("dim") || !root["dim"].is_number_integer() || root["dim"].get<long long>() <= 0 ||
      root["dim"].get<long long>() > 1 << 20)
    return fail(path + ": \"dim\" must be a positive integer (the embedding length)");
  TextEmbeddings t;
  t.dim = root["dim"].get<int>();
  if (auto st = read_side(root, path, "positive", t.dim, true, t.positive, t.positive_prompts); !st)
    return tl::unexpected(st.error());
  if (auto st = read_side(root, path, "negative", t.dim, false, t.negative, t.negative_prompts); !st)
    return tl::unexpected(st.error());
  return t;
}

double clip_score(const ClipVerifierConfig& config, double cos_pos, double cos_neg) {
  if (config.score == kClipScoreCosine) return std::clamp(cos_pos, 0.0, 1.0);
  return 1.0 / (1.0 + std::exp(-config.k * (cos_pos - cos_neg)));
}

ClipVerifier::ClipVerifier(ClipVerifierConfig config, TextEmbeddings text, OnnxImageModel model)
    : config_(std::move(config)), text_(std::move(text)), model_(std::move(model)) {}
ClipVerifier::~ClipVerifier() = default;

Result<std::unique_ptr<ClipVerifier>> ClipVerifier::create(std::shared_ptr<InferenceRuntime> runtime,
                                                           const ClipVerifierConfig& config) {
  if (config.image_encoder.empty()) return fail("verifier.clip.image_encoder is not set");
  auto text = load_text_embeddings(config.text_embeddings);
  if (!text) return tl::unexpected(text.error());
  if (config.score == kClipScoreSigmoidDiff && text->negative.empty())
    return fail(config.text_embeddings +
                ": score sigmoid_diff needs negative prompts; the file lists none (or use score: cosine)");
  auto model =
      OnnxImageModel::load(std::move(runtime), config.image_encoder, config.threads, "CLIP image encoder");
  if (!model) return tl::unexpected(model.error());
  const auto& in = model->input_shape();
  const auto& out = model->output_shape();
  const auto fits = [](std::int64_t d, std::int64_t want) { return d == want || d < 0; };
  if (in.size() != 4 || !fits(in[0], 1) || in[1] != 3 || !fits(in[2], kClipSide) || !fits(in[3], kClipSide))
    return fail(config.image_encoder + ": image encoder input " + shape_text(in) +
                " is not [1, 3, 224, 224] (CLIP's 224 px pre-processing; batch and side may be dynamic)");
  if (out.size() != 2 || !fits(out[0], 1) || out[1] == 0)
    return fail(config.image_encoder + ": image encoder output " + shape_text(out) +
                " is not [1, D] (one embedding)");
  if (out[1] > 0 && out[1] != text->dim)
    return fail(config.image_encoder + ": image encoder outputs D = " + std::to_string(out[1]) + " but " +
                config.text_embeddings + " has dim " + std::to_string(text->dim));
  return std::unique_ptr<ClipVerifier>(new ClipVerifier(config, std::move(*text), std::move(*model)));
}

Result<std::vector<double>> ClipVerifier::embed(const cv::Mat& frame_bgr) {
  if (frame_bgr.empty() || frame_bgr.type() != CV_8UC3)
    return fail("CLIP verifier input must be a non-empty 8-bit BGR image");
  image_to_tensor(frame_bgr, clip_tensor_spec(), blob_);
  auto out = model_.run(blob_, {1, 3, kClipSide, kClipSide});
  if (!out) return tl::unexpected(out.error());
  if (out->values.size() != static_cast<std::size_t>(text_.dim))
    return fail(config_.image_encoder + ": image encoder output " + shape_text(out->shape) + " has " +
                std::to_string(out->values.size()) + " values but " + config_.text_embeddings + " has dim " +
                std::to_string(text_.dim));
  std::vector<double> e(out->values.begin(), out->values.end());
  const double n = norm(e);
  if (!(n > 0.0) || !std::isfinite(n))
    return fail(config_.image_encoder + ": image encoder returned a zero or non-finite embedding");
  for (double& x : e) x /= n;
  return e;
}

Result<ClipScores> ClipVerifier::scores(const cv::Mat& frame_bgr) {
  auto e = embed(frame_bgr);
  if (!e) return tl::unexpected(e.error());
  ClipScores s;
  s.cos_pos = dot(*e, text_.positive);
  s.cos_neg = text_.negative.empty() ? 0.0 : dot(*e, text_.negative);
  s.score = clip_score(config_, s.cos_pos, s.cos_neg);
  return s;
}

Result<double> ClipVerifier::verify(const cv::Mat& frame_bgr, const std::vector<Detection>&) {
  auto s = scores(frame_bgr);
  if (!s) return tl::unexpected(s.error());
  return s->score;
}

}  // namespace workzone
