#pragma once
// The 224 px pre-processing shared by the image-level model stages (CLIP verifier, scene classifier):
// resize the short side, centre crop, RGB, (x/255 - mean)/std, NCHW float. The resize reproduces PIL's
// antialiased resampling (what torchvision's Resize does on the PIL images CLIP and ImageNet models were
// evaluated with), not cv::resize, which aliases badly when a 1080p frame goes down to 224 px.
#include <array>
#include <vector>

#include <opencv2/core.hpp>

namespace workzone {

enum class ResampleFilter {
  kBilinear,  // PIL BILINEAR (triangle, support 1): torchvision's default for Resize
  kBicubic,   // PIL BICUBIC (a = -0.5, support 2): CLIP's preprocess
};

struct ImageTensorSpec {
  int size = 224;                                // output side in pixels
  std::array<double, 3> mean = {0.0, 0.0, 0.0};  // RGB order, on the [0, 1] scale
  std::array<double, 3> stdev = {1.0, 1.0, 1.0};
  ResampleFilter filter = ResampleFilter::kBicubic;
  bool center_crop = true;  // false: squash the whole frame to size x size (no crop)
};

/// CLIP's preprocess (open_clip / OpenAI ViT-B-32): bicubic, short side 224, centre crop, CLIP mean/std.
ImageTensorSpec clip_tensor_spec();
/// torchvision ImageNet evaluation transform at 224 (bilinear, short side 224, centre crop, ImageNet
/// mean/std).
ImageTensorSpec imagenet_tensor_spec();

/// The region of the short-side-resized image that the centre crop keeps, as torchvision computes it:
/// resized size (short = size, long = int(size * long / short)) and the crop's top-left corner.
struct CropGeometry {
  cv::Size resized;
  cv::Point offset;
};
CropGeometry center_crop_geometry(cv::Size input, int size);

/// PIL-style antialiased resampling of an 8-bit BGR image to `out_size`, keeping only the output pixels in
/// `keep` (a sub-rectangle of the full resized image; the default keeps everything). Horizontal pass first,
/// then vertical, each rounded to 8 bits, as PIL does.
cv::Mat resample_like_pil(const cv::Mat& bgr, cv::Size out_size, ResampleFilter filter,
                          cv::Rect keep = cv::Rect());

/// Writes the 1 x 3 x size x size tensor of `bgr` (8-bit BGR, any size) into `out` (RGB planes).
void image_to_tensor(const cv::Mat& bgr, const ImageTensorSpec& spec, std::vector<float>& out);

}  // namespace workzone
