#include "workzone/core/onnx_image_model.hpp"

namespace workzone {

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string s;
  for (auto d : shape) s += (s.empty() ? "" : ", ") + std::to_string(d);
  return "[" + s + "]";
}

#ifndef WORKZONE_HAVE_ORT
// Without ONNX Runtime every load reports that it is unavailable instead of failing to link.
struct OnnxImageModel::Impl {
  std::vector<std::int64_t> none;
  std::vector<std::vector<std::int64_t>> no_inputs;
  std::string path;
};
OnnxImageModel::OnnxImageModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OnnxImageModel::OnnxImageModel(OnnxImageModel&&) noexcept = default;
OnnxImageModel& OnnxImageModel::operator=(OnnxImageModel&&) noexcept = default;
OnnxImageModel::~OnnxImageModel() = default;
const std::vector<std::int64_t>& OnnxImageModel::input_shape() const { return impl_->none; }
const std::vector<std::int64_t>& OnnxImageModel::output_shape() const { return impl_->none; }
const std::vector<std::vector<std::int64_t>>& OnnxImageModel::input_shapes() const {
  return impl_->no_inputs;
}
const std::string& OnnxImageModel::path() const { return impl_->path; }
Result<OnnxImageModel> OnnxImageModel::load(std::shared_ptr<InferenceRuntime>, const std::string& path, int,
                                            const std::string& role, int) {
  return fail(role + " model " + path +
              ": this build has no ONNX Runtime (run scripts/setup.sh and rebuild)");
}
Result<ModelOutput> OnnxImageModel::run(std::vector<float>&, const std::vector<std::int64_t>&) {
  return fail("this build has no ONNX Runtime");
}
Result<ModelOutput> OnnxImageModel::run(const std::vector<ModelInput>&) {
  return fail("this build has no ONNX Runtime");
}
#endif

}  // namespace workzone
