#include <filesystem>

#include <onnxruntime_cxx_api.h>
#include <opencv2/dnn.hpp>

#include "workzone/detect/onnx_detector.hpp"
#include "workzone/detect/roadwork_classes.hpp"
#include "workzone/detect/yolo_decode.hpp"

namespace workzone {
namespace {

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string s;
  for (auto d : shape) s += (s.empty() ? "" : ", ") + std::to_string(d);
  return "[" + s + "]";
}

class OnnxDetector : public Detector {
 public:
  static Result<std::unique_ptr<Detector>> create(const DetectorConfig& config) {
    if (config.model.empty()) return fail("detector.model is not set");
    if (!std::filesystem::is_regular_file(config.model)) return fail(config.model + ": model file not found");
    std::vector<std::string> names = roadwork_class_names();
    if (!config.names.empty()) {
      auto loaded = load_class_names(config.names);
      if (!loaded) return tl::unexpected(loaded.error());
      names = std::move(*loaded);
    }
    auto det = std::unique_ptr<OnnxDetector>(new OnnxDetector(config, std::move(names)));
    try {
      Ort::SessionOptions options;
      options.SetIntraOpNumThreads(config.threads);
      options.SetInterOpNumThreads(1);
      options.SetGraphOptimizationLevel(GraphOptimizationLevel::ORT_ENABLE_ALL);
      det->session_ = std::make_unique<Ort::Session>(det->env_, config.model.c_str(), options);
    } catch (const Ort::Exception& e) {
      return fail(config.model + ": cannot load ONNX model: " + e.what());
    }
    if (auto st = det->inspect(); !st) return tl::unexpected(st.error());
    return std::unique_ptr<Detector>(std::move(det));
  }

  Result<std::vector<Detection>> detect(const cv::Mat& bgr) override {
    if (bgr.empty() || bgr.type() != CV_8UC3)
      return fail("detector input must be a non-empty 8-bit BGR image");
    cv::Mat boxed;
    const Letterbox lb = letterbox(bgr, input_size_, boxed);
    // swapRB: the model expects RGB in [0, 1], NCHW.
    cv::dnn::blobFromImage(boxed, blob_, 1.0 / 255.0, cv::Size(), cv::Scalar(), true, false, CV_32F);
    const std::array<std::int64_t, 4> dims = {1, 3, input_size_.height, input_size_.width};
    try {
      auto memory = Ort::MemoryInfo::CreateCpu(OrtArenaAllocator, OrtMemTypeDefault);
      Ort::Value input = Ort::Value::CreateTensor<float>(memory, blob_.ptr<float>(), blob_.total(),
                                                         dims.data(), dims.size());
      const char* in_names[] = {input_name_.c_str()};
      const char* out_names[] = {output_name_.c_str()};
      auto outputs = session_->Run(Ort::RunOptions{nullptr}, in_names, &input, 1, out_names, 1);
      auto shape = outputs[0].GetTensorTypeAndShapeInfo().GetShape();
      auto layout = resolve_layout(shape, names_.size());
      if (!layout) return fail(config_.model + ": " + layout.error().message);
      YoloDecodeOptions opts{static_cast<float>(config_.confidence_threshold),
                             static_cast<float>(config_.iou_threshold)};
      auto dets = decode_yolo(outputs[0].GetTensorData<float>(), shape, *layout, names_, opts);
      for (Detection& d : dets) d.box = lb.to_native(d.box, bgr.size());
      return dets;
    } catch (const Ort::Exception& e) {
      return fail(config_.model + ": inference failed: " + e.what());
    }
  }

  std::string name() const override {
    return "onnx:" + std::filesystem::path(config_.model).filename().string();
  }

 private:
  OnnxDetector(DetectorConfig config, std::vector<std::string> names)
      : config_(std::move(config)),
        names_(std::move(names)),
        env_(ORT_LOGGING_LEVEL_ERROR, "workzone-detector") {}

  Status inspect() {
    if (session_->GetInputCount() != 1 || session_->GetOutputCount() < 1)
      return fail(config_.model + ": expected one image input and at least one output");
    Ort::AllocatorWithDefaultOptions alloc;
    input_name_ = session_->GetInputNameAllocated(0, alloc).get();
    output_name_ = session_->GetOutputNameAllocated(0, alloc).get();
    auto in_shape = session_->GetInputTypeInfo(0).GetTensorTypeAndShapeInfo().GetShape();
    if (in_shape.size() != 4 || (in_shape[1] != 3 && in_shape[1] != -1) ||
        (in_shape[0] != 1 && in_shape[0] != -1))
      return fail(config_.model + ": model input shape " + shape_text(in_shape) +
                  " is not an image batch [1, 3, H, W]");
    // A fixed-size export decides the letterbox size; a dynamic one takes detector.input_size.
    input_size_ = cv::Size(in_shape[3] > 0 ? static_cast<int>(in_shape[3]) : config_.input_size,
                           in_shape[2] > 0 ? static_cast<int>(in_shape[2]) : config_.input_size);
    auto out_shape = session_->GetOutputTypeInfo(0).GetTensorTypeAndShapeInfo().GetShape();
    // Check the layout now when the export is static, so a mismatched names file fails at start-up.
    if (std::all_of(out_shape.begin(), out_shape.end(), [](std::int64_t d) { return d > 0; })) {
      if (auto layout = resolve_layout(out_shape, names_.size()); !layout)
        return fail(config_.model + ": " + layout.error().message);
    } else if (out_shape.size() != 3) {
      return fail(config_.model + ": model output shape " + shape_text(out_shape) + " is not [1, A, B]");
    }
    return {};
  }

  DetectorConfig config_;
  std::vector<std::string> names_;
  Ort::Env env_;
  std::unique_ptr<Ort::Session> session_;
  std::string input_name_, output_name_;
  cv::Size input_size_;
  cv::Mat blob_;
};

}  // namespace

Result<std::unique_ptr<Detector>> make_onnx_detector(const DetectorConfig& config) {
  return OnnxDetector::create(config);
}

}  // namespace workzone
