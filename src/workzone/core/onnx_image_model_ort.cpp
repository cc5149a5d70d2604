#include <filesystem>

#include "workzone/core/inference_runtime_ort.hpp"
#include "workzone/core/onnx_image_model.hpp"

namespace workzone {

struct OnnxImageModel::Impl {
  std::shared_ptr<InferenceRuntime> runtime;  // keeps the Env alive as long as the session
  std::unique_ptr<Ort::Session> session;
  std::string path;
  std::vector<std::string> input_names;
  std::string output_name;
  std::vector<std::vector<std::int64_t>> input_shapes;
  std::vector<std::int64_t> output_shape;
  Ort::MemoryInfo memory = Ort::MemoryInfo::CreateCpu(OrtArenaAllocator, OrtMemTypeDefault);
};

OnnxImageModel::OnnxImageModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OnnxImageModel::OnnxImageModel(OnnxImageModel&&) noexcept = default;
OnnxImageModel& OnnxImageModel::operator=(OnnxImageModel&&) noexcept = default;
OnnxImageModel::~OnnxImageModel() = default;

const std::vector<std::int64_t>& OnnxImageModel::input_shape() const { return impl_->input_shapes.front(); }
const std::vector<std::vector<std::int64_t>>& OnnxImageModel::input_shapes() const {
  return impl_->input_shapes;
}
const std::vector<std::int64_t>& OnnxImageModel::output_shape() const { return impl_->output_shape; }
const std::string& OnnxImageModel::path() const { return impl_->path; }

Result<OnnxImageModel> OnnxImageModel::load(std::shared_ptr<InferenceRuntime> runtime,
                                            const std::string& path, int threads, const std::string& role,
                                            int inputs) {
  if (!runtime) return fail(role + " model " + path + ": no InferenceRuntime given");
  if (path.empty()) return fail(role + " model path is not set");
  if (!std::filesystem::is_regular_file(path)) return fail(role + " model not found: " + path);
  auto impl = std::make_unique<Impl>();
  impl->runtime = std::move(runtime);
  impl->path = path;
  try {
    Ort::SessionOptions options;
    options.SetIntraOpNumThreads(threads);
    options.SetInterOpNumThreads(1);
    options.SetGraphOptimizationLevel(GraphOptimizationLevel::ORT_ENABLE_ALL);
    impl->session = std::make_unique<Ort::Session>(impl->runtime->impl().env, path.c_str(), options);
    if (impl->session->GetInputCount() != static_cast<std::size_t>(inputs) ||
        impl->session->GetOutputCount() != 1)
      return fail(role + " model " + path + " has " + std::to_string(impl->session->GetInputCount()) +
                  " inputs and " + std::to_string(impl->session->GetOutputCount()) + " outputs; expected " +
                  (inputs == 1 ? std::string("one image input") : std::to_string(inputs) + " inputs") +
                  " and one output");
    Ort::AllocatorWithDefaultOptions allocator;
    for (int i = 0; i < inputs; ++i) {
      impl->input_names.emplace_back(impl->session->GetInputNameAllocated(i, allocator).get());
      // The shape infos are views into the TypeInfo objects, which must stay alive while they are read.
      const Ort::TypeInfo in_type = impl->session->GetInputTypeInfo(i);
      const auto in_info = in_type.GetTensorTypeAndShapeInfo();
      if (in_info.GetElementType() != ONNX_TENSOR_ELEMENT_DATA_TYPE_FLOAT)
        return fail(role + " model " + path + ": input and output must be float32 tensors");
      impl->input_shapes.push_back(in_info.GetShape());
    }
    impl->output_name = impl->session->GetOutputNameAllocated(0, allocator).get();
    const Ort::TypeInfo out_type = impl->session->GetOutputTypeInfo(0);
    const auto out_info = out_type.GetTensorTypeAndShapeInfo();
    if (out_info.GetElementType() != ONNX_TENSOR_ELEMENT_DATA_TYPE_FLOAT)
      return fail(role + " model " + path + ": input and output must be float32 tensors");
    impl->output_shape = out_info.GetShape();
  } catch (const Ort::Exception& e) {
    return fail("cannot load " + role + " model " + path + ": " + e.what());
  }
  return OnnxImageModel(std::move(impl));
}

Result<ModelOutput> OnnxImageModel::run(std::vector<float>& input, const std::vector<std::int64_t>& shape) {
  return run({ModelInput{&input, shape}});
}

Result<ModelOutput> OnnxImageModel::run(const std::vector<ModelInput>& inputs) {
  const std::vector<std::int64_t>& shape = inputs.front().shape;
  if (inputs.size() != impl_->input_names.size())
    return fail(impl_->path + ": " + std::to_string(inputs.size()) + " input tensors given, the model has " +
                std::to_string(impl_->input_names.size()));
  try {
    std::vector<Ort::Value> tensors;
    std::vector<const char*> in_names;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      tensors.push_back(Ort::Value::CreateTensor<float>(impl_->memory, inputs[i].data->data(),
                                                        inputs[i].data->size(), inputs[i].shape.data(),
                                                        inputs[i].shape.size()));
      in_names.push_back(impl_->input_names[i].c_str());
    }
    const char* out_names[] = {impl_->output_name.c_str()};
    auto outputs = impl_->session->Run(Ort::RunOptions{nullptr}, in_names.data(), tensors.data(),
                                       tensors.size(), out_names, 1);
    const auto info = outputs[0].GetTensorTypeAndShapeInfo();
    ModelOutput out;
    out.shape = info.GetShape();
    const float* data = outputs[0].GetTensorData<float>();
    out.values.assign(data, data + info.GetElementCount());
    return out;
  } catch (const Ort::Exception& e) {
    return fail(impl_->path + ": inference failed on input " + shape_text(shape) + ": " + e.what());
  }
}

}  // namespace workzone
