#include "workzone/core/image_tensor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace workzone {
namespace {

// PIL's fixed-point resampling (libImaging/Resample.c): coefficients with 22 fractional bits, rounding
// accumulator, clip to [0, 255] after each pass.
constexpr int kPrecisionBits = 32 - 8 - 2;

double bicubic(double x) {
  constexpr double a = -0.5;
  x = std::abs(x);
  if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1.0;
  if (x < 2.0) return (((x - 5.0) * x + 8.0) * x - 4.0) * a;
  return 0.0;
}

double triangle(double x) {
  x = std::abs(x);
  return x < 1.0 ? 1.0 - x : 0.0;
}

struct Coefficients {
  int ksize = 0;
  std::vector<int> first;  // first input index per output index
  std::vector<int> count;  // taps per output index
  std::vector<std::int32_t> k;
};

Coefficients precompute(int in_size, int out_size, ResampleFilter filter) {
  const double support_1 = filter == ResampleFilter::kBicubic ? 2.0 : 1.0;
  const double scale = static_cast<double>(in_size) / out_size;
  const double filterscale = std::max(scale, 1.0);
  const double support = support_1 * filterscale;
  Coefficients c;
  c.ksize = static_cast<int>(std::ceil(support)) * 2 + 1;
  c.first.resize(out_size);
  c.count.resize(out_size);
  c.k.assign(static_cast<std::size_t>(out_size) * c.ksize, 0);
  std::vector<double> w(c.ksize);
  for (int xx = 0; xx < out_size; ++xx) {
    const double center = (xx + 0.5) * scale;
    const double ss = 1.0 / filterscale;
    int xmin = static_cast<int>(center - support + 0.5);
    xmin = std::max(xmin, 0);
    int xmax = static_cast<int>(center + support + 0.5);
    xmax = std::min(xmax, in_size) - xmin;
    double sum = 0.0;
    for (int x = 0; x < xmax; ++x) {
      const double arg = (x + xmin - center + 0.5) * ss;
      w[x] = filter == ResampleFilter::kBicubic ? bicubic(arg) : triangle(arg);
      sum += w[x];
    }
    for (int x = 0; x < xmax; ++x) {
      const double v = sum != 0.0 ? w[x] / sum : w[x];
      const double fixed = v * static_cast<double>(1 << kPrecisionBits);
      c.k[static_cast<std::size_t>(xx) * c.ksize + x] =
          static_cast<std::int32_t>(v < 0 ? fixed - 0.5 : fixed + 0.5);
    }
    c.first[xx] = xmin;
    c.count[xx] = xmax;
  }
  return c;
}

std::uint8_t clip8(std::int64_t in) {
  if (in >= (std::int64_t{1} << kPrecisionBits << 8)) return 255;
  if (in <= 0) return 0;
  return static_cast<std::uint8_t>(in >> kPrecisionBits);
}

}  // namespace

ImageTensorSpec clip_tensor_spec() {
  ImageTensorSpec s;
  s.mean = {0.48145466, 0.4578275, 0.40821073};
  s.stdev = {0.26862954, 0.26130258, 0.27577711};
  s.filter = ResampleFilter::kBicubic;
  return s;
}

ImageTensorSpec imagenet_tensor_spec() {
  ImageTensorSpec s;
  s.mean = {0.485, 0.456, 0.406};
  s.stdev = {0.229, 0.224, 0.225};
  s.filter = ResampleFilter::kBilinear;
  return s;
}

CropGeometry center_crop_geometry(cv::Size input, int size) {
  CropGeometry g;
  const int w = input.width;
  const int h = input.height;
  if (w <= h) {
    g.resized = cv::Size(size, static_cast<int>(static_cast<double>(size) * h / w));
  } else {
    g.resized = cv::Size(static_cast<int>(static_cast<double>(size) * w / h), size);
  }
  // torchvision CenterCrop: int(round((H - size) / 2.0)), Python rounding (half to even).
  g.offset = cv::Point(static_cast<int>(std::nearbyint((g.resized.width - size) / 2.0)),
                       static_cast<int>(std::nearbyint((g.resized.height - size) / 2.0)));
  return g;
}

cv::Mat resample_like_pil(const cv::Mat& bgr, cv::Size out_size, ResampleFilter filter, cv::Rect keep) {
  CV_Assert(bgr.type() == CV_8UC3 && !bgr.empty() && out_size.width > 0 && out_size.height > 0);
  if (keep.area() == 0) keep = cv::Rect(cv::Point(0, 0), out_size);
  CV_Assert((keep & cv::Rect(cv::Point(0, 0), out_size)) == keep);

  // Input rows the vertical pass reads for the kept output rows.
  const bool resize_y = bgr.rows != out_size.height;
  const bool resize_x = bgr.cols != out_size.width;
  const Coefficients cy = resize_y ? precompute(bgr.rows, out_size.height, filter) : Coefficients{};
  const Coefficients cx = resize_x ? precompute(bgr.cols, out_size.width, filter) : Coefficients{};
  int row0 = keep.y;
  int row1 = keep.y + keep.height;
  if (resize_y) {
    row0 = cy.first[keep.y];
    row1 = cy.first[keep.y + keep.height - 1] + cy.count[keep.y + keep.height - 1];
  }

  // Horizontal pass over rows [row0, row1), kept output columns only.
  cv::Mat horiz(row1 - row0, keep.width, CV_8UC3);
  for (int y = row0; y < row1; ++y) {
    const auto* src = bgr.ptr<cv::Vec3b>(y);
    auto* dst = horiz.ptr<cv::Vec3b>(y - row0);
    for (int xx = 0; xx < keep.width; ++xx) {
      const int ox = keep.x + xx;
      if (!resize_x) {
        dst[xx] = src[ox];
        continue;
      }
      const std::int32_t* k = &cx.k[static_cast<std::size_t>(ox) * cx.ksize];
      const int x0 = cx.first[ox];
      std::int64_t acc[3] = {1 << (kPrecisionBits - 1), 1 << (kPrecisionBits - 1), 1 << (kPrecisionBits - 1)};
      for (int t = 0; t < cx.count[ox]; ++t) {
        const cv::Vec3b& p = src[x0 + t];
        for (int c = 0; c < 3; ++c) acc[c] += static_cast<std::int64_t>(p[c]) * k[t];
      }
      dst[xx] = cv::Vec3b(clip8(acc[0]), clip8(acc[1]), clip8(acc[2]));
    }
  }
  if (!resize_y) return horiz;

  // Vertical pass for the kept output rows.
  cv::Mat out(keep.height, keep.width, CV_8UC3);
  for (int yy = 0; yy < keep.height; ++yy) {
    const int oy = keep.y + yy;
    const std::int32_t* k = &cy.k[static_cast<std::size_t>(oy) * cy.ksize];
    const int y0 = cy.first[oy] - row0;
    auto* dst = out.ptr<cv::Vec3b>(yy);
    for (int x = 0; x < keep.width; ++x) {
      std::int64_t acc[3] = {1 << (kPrecisionBits - 1), 1 << (kPrecisionBits - 1), 1 << (kPrecisionBits - 1)};
      for (int t = 0; t < cy.count[oy]; ++t) {
        const cv::Vec3b& p = horiz.at<cv::Vec3b>(y0 + t, x);
        for (int c = 0; c < 3; ++c) acc[c] += static_cast<std::int64_t>(p[c]) * k[t];
      }
      dst[x] = cv::Vec3b(clip8(acc[0]), clip8(acc[1]), clip8(acc[2]));
    }
  }
  return out;
}

void image_to_tensor(const cv::Mat& bgr, const ImageTensorSpec& spec, std::vector<float>& out) {
  const int s = spec.size;
  cv::Mat crop;
  if (spec.center_crop) {
    const CropGeometry g = center_crop_geometry(bgr.size(), s);
    crop = resample_like_pil(bgr, g.resized, spec.filter, cv::Rect(g.offset, cv::Size(s, s)));
  } else {
    crop = resample_like_pil(bgr, cv::Size(s, s), spec.filter);
  }
  const std::size_t plane = static_cast<std::size_t>(s) * s;
  out.resize(3 * plane);
  for (int c = 0; c < 3; ++c) {  // c is the RGB channel; BGR index 2 - c
    const auto scale = static_cast<float>(1.0 / (255.0 * spec.stdev[c]));
    const auto shift = static_cast<float>(spec.mean[c] / spec.stdev[c]);
    float* dst = out.data() + c * plane;
    for (int y = 0; y < s; ++y) {
      const auto* row = crop.ptr<cv::Vec3b>(y);
      for (int x = 0; x < s; ++x) dst[static_cast<std::size_t>(y) * s + x] = row[x][2 - c] * scale - shift;
    }
  }
}

}  // namespace workzone
