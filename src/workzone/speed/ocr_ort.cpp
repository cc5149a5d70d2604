#include <cmath>
#include <filesystem>

#include <onnxruntime_cxx_api.h>
#include <opencv2/imgproc.hpp>

#include "workzone/core/inference_runtime_ort.hpp"
#include "workzone/speed/ocr.hpp"

namespace workzone {

namespace {

std::string shape_text(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? "," : "") + std::to_string(shape[i]);
  return s + "]";
}

// One ONNX session with a single input and a single output, validated against the expected rank.
struct Model {
  std::shared_ptr<InferenceRuntime> runtime;  // keeps the Env alive as long as the session
  std::unique_ptr<Ort::Session> session;
  std::string input_name;
  std::string output_name;
  std::vector<int64_t> input_shape;
  std::vector<int64_t> output_shape;
  Ort::MemoryInfo memory = Ort::MemoryInfo::CreateCpu(OrtArenaAllocator, OrtMemTypeDefault);

  Result<std::vector<Ort::Value>> run(std::vector<float>& data, const std::vector<int64_t>& shape) {
    try {
      Ort::Value input =
          Ort::Value::CreateTensor<float>(memory, data.data(), data.size(), shape.data(), shape.size());
      const char* in_names[] = {input_name.c_str()};
      const char* out_names[] = {output_name.c_str()};
      return session->Run(Ort::RunOptions{nullptr}, in_names, &input, 1, out_names, 1);
    } catch (const Ort::Exception& e) {
      return fail("ONNX Runtime failed on input " + shape_text(shape) + ": " + e.what());
    }
  }
};

Result<Model> load_model(std::shared_ptr<InferenceRuntime> runtime, const std::string& path, int threads,
                         const char* role) {
  if (!std::filesystem::exists(path))
    return fail(std::string("OCR ") + role + " model not found: " + path + " (run scripts/setup.sh)");
  Model m;
  m.runtime = std::move(runtime);
  try {
    Ort::SessionOptions options;
    options.SetIntraOpNumThreads(threads);
    options.SetInterOpNumThreads(1);
    options.SetGraphOptimizationLevel(GraphOptimizationLevel::ORT_ENABLE_ALL);
    m.session = std::make_unique<Ort::Session>(m.runtime->impl().env, path.c_str(), options);
    if (m.session->GetInputCount() != 1 || m.session->GetOutputCount() != 1)
      return fail(std::string("OCR ") + role + " model " + path + " must have one input and one output");
    Ort::AllocatorWithDefaultOptions allocator;
    m.input_name = m.session->GetInputNameAllocated(0, allocator).get();
    m.output_name = m.session->GetOutputNameAllocated(0, allocator).get();
    m.input_shape = m.session->GetInputTypeInfo(0).GetTensorTypeAndShapeInfo().GetShape();
    m.output_shape = m.session->GetOutputTypeInfo(0).GetTensorTypeAndShapeInfo().GetShape();
  } catch (const Ort::Exception& e) {
    return fail(std::string("cannot load OCR ") + role + " model " + path + ": " + e.what());
  }
  return m;
}

// NCHW float tensor from a BGR image, (x/255 - mean)/std per channel, written into `out` at width `pad_w`
// (columns beyond the image stay at `fill`).
void to_chw(const cv::Mat& bgr, const double mean[3], const double stdv[3], int pad_w, float fill,
            std::vector<float>& out) {
  const int h = bgr.rows;
  const int w = bgr.cols;
  out.assign(static_cast<std::size_t>(3) * h * pad_w, fill);
  for (int c = 0; c < 3; ++c) {
    const auto scale = static_cast<float>(1.0 / (255.0 * stdv[c]));
    const auto shift = static_cast<float>(-mean[c] / stdv[c]);
    float* plane = out.data() + static_cast<std::size_t>(c) * h * pad_w;
    for (int y = 0; y < h; ++y) {
      const auto* src = bgr.ptr<cv::Vec3b>(y);
      float* dst = plane + static_cast<std::size_t>(y) * pad_w;
      for (int x = 0; x < w; ++x) dst[x] = static_cast<float>(src[x][c]) * scale + shift;
    }
  }
}

cv::Mat as_bgr(const cv::Mat& image) {
  if (image.type() == CV_8UC3) return image;
  cv::Mat out;
  if (image.type() == CV_8UC1)
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  else if (image.type() == CV_8UC4)
    cv::cvtColor(image, out, cv::COLOR_BGRA2BGR);
  return out;
}

}  // namespace

struct TextDetector::Impl {
  Model model;
  OcrConfig config;
  std::vector<float> buffer;
};

TextDetector::TextDetector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TextDetector::TextDetector(TextDetector&&) noexcept = default;
TextDetector& TextDetector::operator=(TextDetector&&) noexcept = default;
TextDetector::~TextDetector() = default;

Result<TextDetector> TextDetector::load(std::shared_ptr<InferenceRuntime> runtime, const OcrConfig& config) {
  if (!runtime) return fail("TextDetector needs an InferenceRuntime");
  const std::string path = (std::filesystem::path(ocr_model_dir(config)) / config.det_model).string();
  auto model = load_model(std::move(runtime), path, config.threads, "detection");
  if (!model) return tl::unexpected(model.error());
  const auto& in = model->input_shape;
  const auto& out = model->output_shape;
  if (in.size() != 4 || in[1] != 3 || out.size() != 4 || (out[1] != 1 && out[1] != -1))
    return fail("OCR detection model " + path + " has input " + shape_text(in) + " and output " +
                shape_text(out) + "; expected [N,3,H,W] -> [N,1,H,W] (a DB text detector)");
  auto impl = std::make_unique<Impl>();
  impl->model = std::move(*model);
  impl->config = config;
  return TextDetector(std::move(impl));
}

Result<std::vector<TextBox>> TextDetector::detect(const cv::Mat& image) {
  const cv::Mat bgr = as_bgr(image);
  if (bgr.empty()) return fail("text detection needs a non-empty 8-bit image");
  auto& m = impl_->model;
  const int max_side = impl_->config.det_max_side;
  // PaddleOCR's limit_type "max": shrink so the long side fits, never enlarge; both sides multiples of 32.
  const double ratio = std::min(1.0, static_cast<double>(max_side) / std::max(bgr.rows, bgr.cols));
  const int rh = std::max(32, static_cast<int>(std::lround(bgr.rows * ratio / 32.0)) * 32);
  const int rw = std::max(32, static_cast<int>(std::lround(bgr.cols * ratio / 32.0)) * 32);
  cv::Mat resized;
  cv::resize(bgr, resized, cv::Size(rw, rh), 0, 0, cv::INTER_LINEAR);
  static constexpr double kMean[3] = {0.485, 0.456, 0.406};
  static constexpr double kStd[3] = {0.229, 0.224, 0.225};
  to_chw(resized, kMean, kStd, rw, 0.0F, impl_->buffer);
  auto outputs = m.run(impl_->buffer, {1, 3, rh, rw});
  if (!outputs) return tl::unexpected(outputs.error());
  const auto shape = (*outputs)[0].GetTensorTypeAndShapeInfo().GetShape();
  if (shape.size() != 4 || shape[2] != rh || shape[3] != rw)
    return fail("OCR detection output " + shape_text(shape) + " does not match input " + std::to_string(rh) +
                "x" + std::to_string(rw));
  const cv::Mat prob(rh, rw, CV_32F, const_cast<float*>((*outputs)[0].GetTensorData<float>()));
  DbParams params;
  params.threshold = impl_->config.det_threshold;
  params.box_threshold = impl_->config.det_box_threshold;
  params.unclip_ratio = impl_->config.det_unclip_ratio;
  return db_boxes(prob, bgr.size(), params);
}

struct TextRecognizer::Impl {
  Model model;
  OcrConfig config;
  std::vector<std::string> keys;
  std::vector<char> allowed;  // per class; empty = the whole vocabulary
  int height = 48;
  std::vector<float> buffer;
};

TextRecognizer::TextRecognizer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TextRecognizer::TextRecognizer(TextRecognizer&&) noexcept = default;
TextRecognizer& TextRecognizer::operator=(TextRecognizer&&) noexcept = default;
TextRecognizer::~TextRecognizer() = default;

Result<TextRecognizer> TextRecognizer::load(std::shared_ptr<InferenceRuntime> runtime,
                                            const OcrConfig& config) {
  if (!runtime) return fail("TextRecognizer needs an InferenceRuntime");
  const auto dir = std::filesystem::path(ocr_model_dir(config));
  auto keys = load_ocr_keys((dir / config.keys).string());
  if (!keys) return tl::unexpected(keys.error());
  const std::string path = (dir / config.rec_model).string();
  auto model = load_model(std::move(runtime), path, config.threads, "recognition");
  if (!model) return tl::unexpected(model.error());
  const auto& in = model->input_shape;
  const auto& out = model->output_shape;
  const auto classes = static_cast<int64_t>(keys->size() + 2);
  if (in.size() != 4 || in[1] != 3 || out.size() != 3 || (out[2] != -1 && out[2] != classes))
    return fail("OCR recognition model " + path + " has input " + shape_text(in) + " and output " +
                shape_text(out) + "; expected [N,3,48,W] -> [N,T," + std::to_string(classes) + "] (blank + " +
                std::to_string(keys->size()) + " keys + space)");
  auto impl = std::make_unique<Impl>();
  impl->height = in[2] > 0 ? static_cast<int>(in[2]) : 48;
  impl->model = std::move(*model);
  impl->config = config;
  impl->keys = std::move(*keys);
  if (config.charset == "ascii") impl->allowed = ascii_class_mask(impl->keys);
  return TextRecognizer(std::move(impl));
}

Result<DecodedText> TextRecognizer::recognize(const cv::Mat& image) {
  const cv::Mat bgr = as_bgr(image);
  if (bgr.empty()) return fail("text recognition needs a non-empty 8-bit image");
  const int h = impl_->height;
  const auto& cfg = impl_->config;
  const double ratio = static_cast<double>(bgr.cols) / bgr.rows;
  const int resized_w = std::clamp(static_cast<int>(std::ceil(h * ratio)), 1, cfg.rec_max_width);
  // PP-OCR is trained on lines padded to at least 320 px; padding is 0 after normalisation (grey 127.5).
  const int input_w = std::max(resized_w, cfg.rec_min_width);
  cv::Mat resized;
  cv::resize(bgr, resized, cv::Size(resized_w, h), 0, 0, cv::INTER_LINEAR);
  static constexpr double kMean[3] = {0.5, 0.5, 0.5};
  static constexpr double kStd[3] = {0.5, 0.5, 0.5};
  to_chw(resized, kMean, kStd, input_w, 0.0F, impl_->buffer);
  auto outputs = impl_->model.run(impl_->buffer, {1, 3, h, input_w});
  if (!outputs) return tl::unexpected(outputs.error());
  const auto shape = (*outputs)[0].GetTensorTypeAndShapeInfo().GetShape();
  const auto classes = static_cast<int64_t>(impl_->keys.size() + 2);
  if (shape.size() != 3 || shape[2] != classes)
    return fail("OCR recognition output " + shape_text(shape) + " has not " + std::to_string(classes) +
                " classes");
  return ctc_greedy_decode((*outputs)[0].GetTensorData<float>(), static_cast<int>(shape[1]),
                           static_cast<int>(shape[2]), impl_->keys,
                           impl_->allowed.empty() ? nullptr : &impl_->allowed);
}

}  // namespace workzone
