#include "workzone/verify/crop_verifier.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <yaml-cpp/yaml.h>
#include <opencv2/imgproc.hpp>

#include "workzone/core/onnx_image_model.hpp"
#include "workzone/detect/cue_detector.hpp"

namespace workzone {
namespace fs = std::filesystem;

Result<CropVerifierCard> load_crop_verifier_card(const std::string& path) {
  if (!fs::is_regular_file(path)) return fail("crop verifier card not found: " + path);
  CropVerifierCard card;
  try {
    const YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) return fail(path + ": the crop verifier card must be a mapping");
    card.input = root["input"].as<int>(card.input);
    card.context = root["context"].as<double>(card.context);
    card.min_side = root["min_side"].as<double>(card.min_side);
    card.fill = root["fill"].as<int>(card.fill);
    const YAML::Node classes = root["classes"];
    if (!classes || !classes.IsSequence() || classes.size() < 2)
      return fail(path + ": 'classes' must list at least background and one work-zone class");
    for (const auto& c : classes) {
      CropVerifierCard::Class k;
      k.name = c["name"].as<std::string>("");
      if (c["roadwork"] && !c["roadwork"].IsNull()) k.roadwork = c["roadwork"].as<std::string>();
      if (k.name.empty()) return fail(path + ": a class without a name");
      card.classes.push_back(std::move(k));
    }
    if (const YAML::Node pc = root["proposal_classes"]; pc) {
      if (!pc.IsSequence()) return fail(path + ": 'proposal_classes' must be a list of class names");
      for (const auto& c : pc) card.proposal_classes.push_back(c.as<std::string>());
    }
  } catch (const YAML::Exception& e) {
    return fail(path + ": " + e.what());
  }
  if (card.input < 8 || card.input > 512) return fail(path + ": input must be 8-512 pixels");
  if (!(card.context >= 1.0 && card.context <= 10.0)) return fail(path + ": context must be 1-10");
  if (!(card.min_side >= 1.0)) return fail(path + ": min_side must be >= 1");
  if (card.fill < 0 || card.fill > 255) return fail(path + ": fill must be 0-255");
  if (!card.classes.front().roadwork.empty())
    return fail(path + ": the first class must be background (roadwork: null)");
  return card;
}

cv::Mat crop_square(const cv::Mat& frame, const cv::Rect2f& box, const CropVerifierCard& card) {
  const double w = std::max(1.0, static_cast<double>(box.width));
  const double h = std::max(1.0, static_cast<double>(box.height));
  const double side = std::max(card.min_side, card.context * std::max(w, h));
  const double cx = box.x + 0.5 * box.width;
  const double cy = box.y + 0.5 * box.height;
  const int left = static_cast<int>(std::floor(cx - side / 2));
  const int top = static_cast<int>(std::floor(cy - side / 2));
  const int s = static_cast<int>(std::ceil(side));
  cv::Mat square(s, s, CV_8UC3, cv::Scalar::all(card.fill));
  const cv::Rect src = cv::Rect(left, top, s, s) & cv::Rect(0, 0, frame.cols, frame.rows);
  if (src.area() > 0) frame(src).copyTo(square(cv::Rect(src.x - left, src.y - top, src.width, src.height)));
  cv::Mat out;
  cv::resize(square, out, cv::Size(card.input, card.input), 0, 0,
             s >= card.input ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

std::vector<float> proposal_features(const Detection& p, cv::Size frame, const CropVerifierCard& card) {
  const double H = std::max(1, frame.height);
  const double w = std::max(1.0, static_cast<double>(p.box.width));
  const double h = std::max(1.0, static_cast<double>(p.box.height));
  std::vector<float> f = {static_cast<float>(h / H), static_cast<float>(std::log(h / w)),
                          static_cast<float>((p.box.y + 0.5 * p.box.height) / H),
                          static_cast<float>((p.box.y + p.box.height) / H), p.score};
  for (const std::string& c : card.proposal_classes) f.push_back(c == p.class_name ? 1.0F : 0.0F);
  return f;
}

std::string default_crop_verifier_dir() {
  return (fs::path(WORKZONE_SOURCE_DIR) / "models" / "crop_verifier").string();
}

bool verifies_class(const std::string& class_name) { return class_name != kRegulatorySignClass; }

namespace {

struct Track {
  cv::Rect2f box;
  std::vector<std::vector<float>> history;  // the last classifications' probabilities
  std::vector<float> mean;
  double verified_at = -1e300;
  float verified_height = 0.0F;
  double seen_at = 0.0;
};

}  // namespace

struct CropVerifier::Impl {
  CropVerifierConfig config;
  CropVerifierCard card;
  OnnxImageModel model;
  std::vector<Track> tracks;
  CropVerifierStats stats;
  std::vector<float> pixels, geometry;

  Impl(CropVerifierConfig c, CropVerifierCard k, OnnxImageModel m)
      : config(std::move(c)), card(std::move(k)), model(std::move(m)) {}

  void update(Track& t, const float* p) {
    t.history.emplace_back(p, p + card.classes.size());
    if (static_cast<int>(t.history.size()) > config.track_history) t.history.erase(t.history.begin());
    t.mean.assign(card.classes.size(), 0.0F);
    for (const auto& h : t.history)
      for (std::size_t i = 0; i < h.size(); ++i) t.mean[i] += h[i] / static_cast<float>(t.history.size());
  }
};

CropVerifier::CropVerifier(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CropVerifier::~CropVerifier() = default;

Result<std::unique_ptr<CropVerifier>> CropVerifier::create(std::shared_ptr<InferenceRuntime> runtime,
                                                           const CropVerifierConfig& config) {
  const fs::path dir = default_crop_verifier_dir();
  const std::string model_path = config.model.empty() ? (dir / "crop_verifier.onnx").string() : config.model;
  const std::string card_path = !config.card.empty()
                                    ? config.card
                                    : (fs::path(model_path).parent_path() / "crop_verifier.yaml").string();
  auto card = load_crop_verifier_card(card_path);
  if (!card) return tl::unexpected(card.error());
  auto model = OnnxImageModel::load(std::move(runtime), model_path, config.threads, "crop verifier", 2);
  if (!model) return tl::unexpected(model.error());
  const auto fits = [](std::int64_t d, std::int64_t want) { return d == want || d < 0; };
  const auto& ins = model->input_shapes();
  const std::int64_t side = card->input;
  if (ins[0].size() != 4 || ins[0][1] != 3 || !fits(ins[0][2], side) || !fits(ins[0][3], side))
    return fail(model_path + ": crop verifier input " + shape_text(ins[0]) + " is not [N, 3, " +
                std::to_string(side) + ", " + std::to_string(side) + "] (the card " + card_path + " says " +
                std::to_string(side) + " px)");
  const auto nf = static_cast<std::int64_t>(card->feature_count());
  if (ins[1].size() != 2 || !fits(ins[1][1], nf))
    return fail(model_path + ": crop verifier feature input " + shape_text(ins[1]) + " is not [N, " +
                std::to_string(nf) + "] (the card " + card_path + " names " +
                std::to_string(card->proposal_classes.size()) + " proposal classes)");
  const auto& out = model->output_shape();
  const auto n = static_cast<std::int64_t>(card->classes.size());
  if (out.size() != 2 || !fits(out[1], n))
    return fail(model_path + ": crop verifier output " + shape_text(out) + " is not [N, " +
                std::to_string(n) + "] (one probability per class of " + card_path + ")");
  return std::unique_ptr<CropVerifier>(
      new CropVerifier(std::make_unique<Impl>(config, std::move(*card), std::move(*model))));
}

Result<std::vector<Detection>> CropVerifier::step(const cv::Mat& frame,
                                                  const std::vector<Detection>& proposals, double time_sec) {
  Impl& m = *impl_;
  ++m.stats.frames;
  // Associate: each verified proposal continues the free track it overlaps most (IoU >= track_iou).
  std::vector<int> track_of(proposals.size(), -1);
  std::vector<bool> taken(m.tracks.size(), false);
  for (std::size_t i = 0; i < proposals.size(); ++i) {
    if (!verifies_class(proposals[i].class_name)) continue;
    double best = m.config.track_iou;
    for (std::size_t k = 0; k < m.tracks.size(); ++k) {
      const double v = box_iou(proposals[i].box, m.tracks[k].box);
      if (!taken[k] && v >= best) {
        best = v;
        track_of[i] = static_cast<int>(k);
      }
    }
    if (track_of[i] >= 0) taken[static_cast<std::size_t>(track_of[i])] = true;
  }
  // Spawn tracks for the rest; decide which proposals need the model this frame.
  std::vector<std::size_t> to_classify;
  for (std::size_t i = 0; i < proposals.size(); ++i) {
    if (!verifies_class(proposals[i].class_name)) continue;
    ++m.stats.proposals;
    if (track_of[i] < 0) {
      track_of[i] = static_cast<int>(m.tracks.size());
      m.tracks.push_back(Track{});
      taken.push_back(true);
    }
    Track& t = m.tracks[static_cast<std::size_t>(track_of[i])];
    const float h = proposals[i].box.height;
    const double grown = t.verified_height > 0 ? std::max(h / t.verified_height, t.verified_height / h) : 1e9;
    if (t.mean.empty() || time_sec - t.verified_at >= m.config.reverify_s || grown > m.config.regrow_ratio)
      to_classify.push_back(i);
    t.box = proposals[i].box;
    t.seen_at = time_sec;
  }
  if (!to_classify.empty()) {
    const int s = m.card.input;
    const auto n = static_cast<std::int64_t>(to_classify.size());
    m.pixels.assign(static_cast<std::size_t>(n) * 3 * s * s, 0.0F);
    const std::size_t nf = m.card.feature_count();
    m.geometry.assign(static_cast<std::size_t>(n) * nf, 0.0F);
    for (std::size_t j = 0; j < to_classify.size(); ++j) {
      const Detection& d = proposals[to_classify[j]];
      const cv::Mat crop = crop_square(frame, d.box, m.card);
      float* dst = m.pixels.data() + j * 3 * s * s;
      for (int y = 0; y < s; ++y) {
        const auto* row = crop.ptr<cv::Vec3b>(y);
        for (int x = 0; x < s; ++x)
          for (int c = 0; c < 3; ++c) dst[(c * s + y) * s + x] = static_cast<float>(row[x][c]);
      }
      const std::vector<float> f = proposal_features(d, frame.size(), m.card);
      std::copy(f.begin(), f.end(), m.geometry.begin() + static_cast<std::ptrdiff_t>(j * nf));
    }
    auto out = m.model.run(
        {ModelInput{&m.pixels, {n, 3, s, s}}, ModelInput{&m.geometry, {n, static_cast<std::int64_t>(nf)}}});
    if (!out) return tl::unexpected(out.error());
    const std::size_t k = m.card.classes.size();
    if (out->values.size() != static_cast<std::size_t>(n) * k)
      return fail(m.model.path() + ": crop verifier output " + shape_text(out->shape) + " for " +
                  std::to_string(n) + " crops");
    m.stats.classified += n;
    for (std::size_t j = 0; j < to_classify.size(); ++j) {
      Track& t = m.tracks[static_cast<std::size_t>(track_of[to_classify[j]])];
      m.update(t, out->values.data() + j * k);
      t.verified_at = time_sec;
      t.verified_height = proposals[to_classify[j]].box.height;
    }
  }
  // Emit: the most probable work-zone class of each track, when probable enough.
  std::vector<Detection> result;
  for (std::size_t i = 0; i < proposals.size(); ++i) {
    if (!verifies_class(proposals[i].class_name)) {
      result.push_back(proposals[i]);
      continue;
    }
    const Track& t = m.tracks[static_cast<std::size_t>(track_of[i])];
    if (m.config.score == kCropVerifierScoreVeto) {
      if (1.0F - t.mean[0] < m.config.min_probability) {
        ++m.stats.rejected;
        continue;
      }
      result.push_back(proposals[i]);
      continue;
    }
    std::size_t best = 1;
    for (std::size_t c = 2; c < t.mean.size(); ++c)
      if (t.mean[c] > t.mean[best]) best = c;
    if (t.mean[best] < m.config.min_probability) {
      ++m.stats.rejected;
      continue;
    }
    Detection d = proposals[i];
    d.class_name = m.card.classes[best].roadwork;
    d.score = t.mean[best];
    result.push_back(std::move(d));
  }
  // Prune tracks not seen for a re-verification period.
  std::erase_if(m.tracks, [&](const Track& t) { return time_sec - t.seen_at > m.config.reverify_s; });
  return result;
}

void CropVerifier::reset() { impl_->tracks.clear(); }
std::string CropVerifier::name() const { return "onnx:" + fs::path(impl_->model.path()).filename().string(); }
const CropVerifierCard& CropVerifier::card() const { return impl_->card; }
const CropVerifierStats& CropVerifier::stats() const { return impl_->stats; }

}  // namespace workzone
