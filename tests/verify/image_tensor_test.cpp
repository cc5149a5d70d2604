// The shared 224 px pre-processing (core/image_tensor): torchvision's resize/crop geometry, PIL's
// antialiased resampling, and the RGB / mean / std / NCHW layout.
#include <gtest/gtest.h>

#include "workzone/core/image_tensor.hpp"

namespace workzone {
namespace {

TEST(ImageTensor, CropGeometryFollowsTorchvision) {
  // 1920x1080: short side 224, long int(224 * 1920 / 1080) = int(398.2) = 398, crop left (398 - 224) / 2
  // = 87.
  CropGeometry g = center_crop_geometry(cv::Size(1920, 1080), 224);
  EXPECT_EQ(g.resized, cv::Size(398, 224));
  EXPECT_EQ(g.offset, cv::Point(87, 0));
  // Portrait 480x640: int(224 * 640 / 480) = 298, top (298 - 224) / 2 = 37.
  g = center_crop_geometry(cv::Size(480, 640), 224);
  EXPECT_EQ(g.resized, cv::Size(224, 298));
  EXPECT_EQ(g.offset, cv::Point(0, 37));
  // Python's round() is half-to-even: 0.5 -> 0, 1.5 -> 2.
  EXPECT_EQ(center_crop_geometry(cv::Size(225, 224), 224).offset, cv::Point(0, 0));
  EXPECT_EQ(center_crop_geometry(cv::Size(227, 224), 224).offset, cv::Point(2, 0));
}

TEST(ImageTensor, BilinearDownscaleIsPilsAntialiasedKernel) {
  // A 2x bilinear reduction in PIL is the kernel [1, 3, 3, 1] / 8, renormalised at the borders:
  // columns 0, 32, ..., 224 -> (3*32 + 64) / 7 = 22.86 -> 23, (32 + 3*64 + 3*96 + 128) / 8 = 80, 144,
  // (160 + 3*192 + 3*224) / 7 = 201.14 -> 201.
  cv::Mat ramp(8, 8, CV_8UC3);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const auto v = static_cast<unsigned char>(32 * x);
      ramp.at<cv::Vec3b>(y, x) = cv::Vec3b(v, v, static_cast<unsigned char>(255 - v));
    }
  cv::Mat out = resample_like_pil(ramp, cv::Size(4, 4), ResampleFilter::kBilinear);
  ASSERT_EQ(out.size(), cv::Size(4, 4));
  const int expected[] = {23, 80, 144, 201};
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) {
      EXPECT_EQ(out.at<cv::Vec3b>(y, x)[0], expected[x]) << x << "," << y;
      EXPECT_EQ(out.at<cv::Vec3b>(y, x)[2], 255 - expected[x]) << x << "," << y;
    }
  }
  // Keeping a sub-rectangle gives the same pixels as resizing everything and cropping.
  cv::Mat part = resample_like_pil(ramp, cv::Size(4, 4), ResampleFilter::kBilinear, cv::Rect(1, 2, 2, 2));
  EXPECT_EQ(part.at<cv::Vec3b>(0, 0), out.at<cv::Vec3b>(2, 1));
  EXPECT_EQ(part.at<cv::Vec3b>(1, 1), out.at<cv::Vec3b>(3, 2));
}

TEST(ImageTensor, BicubicKeepsSolidColoursExactly) {
  // The bicubic kernel has negative lobes; normalised coefficients must still map a constant to itself.
  cv::Mat solid(1080, 1920, CV_8UC3, cv::Scalar(17, 128, 251));
  cv::Mat out = resample_like_pil(solid, cv::Size(398, 224), ResampleFilter::kBicubic);
  cv::Mat diff;
  cv::absdiff(out, cv::Scalar(17, 128, 251), diff);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0);
}

TEST(ImageTensor, ClipLayoutOfAKnownImage) {
  // 448x224: short side already 224, so no resampling; the centre crop keeps columns 112..335, i.e. the
  // left half is colour A (BGR 10, 20, 30) and the right half colour B (BGR 250, 128, 0).
  cv::Mat img(224, 448, CV_8UC3, cv::Scalar(10, 20, 30));
  img(cv::Rect(224, 0, 224, 224)).setTo(cv::Scalar(250, 128, 0));
  std::vector<float> t;
  image_to_tensor(img, clip_tensor_spec(), t);
  ASSERT_EQ(t.size(), 3U * 224 * 224);
  const double mean[3] = {0.48145466, 0.4578275, 0.40821073};
  const double stdv[3] = {0.26862954, 0.26130258, 0.27577711};
  const double rgb_a[3] = {30, 20, 10};
  const double rgb_b[3] = {0, 128, 250};
  const auto at = [&](int c, int y, int x) {
    return t[static_cast<std::size_t>(c) * 224 * 224 + y * 224 + x];
  };
  for (int c = 0; c < 3; ++c) {
    const double a = (rgb_a[c] / 255.0 - mean[c]) / stdv[c];
    const double b = (rgb_b[c] / 255.0 - mean[c]) / stdv[c];
    EXPECT_NEAR(at(c, 0, 0), a, 1e-5) << c;
    EXPECT_NEAR(at(c, 223, 111), a, 1e-5) << c;
    EXPECT_NEAR(at(c, 0, 112), b, 1e-5) << c;
    EXPECT_NEAR(at(c, 100, 223), b, 1e-5) << c;
  }
  // Channel 0 is red: B's red is 0, so (0 - 0.48145466) / 0.26862954 = -1.79226.
  EXPECT_NEAR(at(0, 5, 200), -1.7922625, 1e-5);
}

TEST(ImageTensor, SquashUsesTheWholeFrame) {
  // Left third red, rest black, 672x224 squashed to 224x224 (3x horizontal reduction): the left ~74 output
  // columns stay pure red, the right ones black; a centre crop would have cut the red off entirely.
  cv::Mat img(224, 672, CV_8UC3, cv::Scalar(0, 0, 0));
  img(cv::Rect(0, 0, 224, 224)).setTo(cv::Scalar(0, 0, 255));
  ImageTensorSpec spec = imagenet_tensor_spec();
  spec.center_crop = false;
  std::vector<float> t;
  image_to_tensor(img, spec, t);
  const double red = (1.0 - 0.485) / 0.229;
  const double black = (0.0 - 0.485) / 0.229;
  EXPECT_NEAR(t[10 * 224 + 10], red, 1e-5);
  EXPECT_NEAR(t[10 * 224 + 200], black, 1e-5);
  spec.center_crop = true;
  image_to_tensor(img, spec, t);
  EXPECT_NEAR(t[10 * 224 + 10], black, 1e-5);
}

}  // namespace
}  // namespace workzone
