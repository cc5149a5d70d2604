// Frame sources: true indices and timestamps under a stride, sorted folders, GStreamer, and clear errors.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "workzone/io/frame_source.hpp"

namespace workzone {
namespace {
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("workzone_io_test_" + std::to_string(getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

/// A 25 fps clip whose frame k shows the number k (for checking that the right frames come back).
fs::path make_clip(const fs::path& dir, int frames) {
  const fs::path path = dir / "clip.mp4";
  cv::VideoWriter w(path.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 25.0, cv::Size(160, 96));
  EXPECT_TRUE(w.isOpened());
  for (int k = 0; k < frames; ++k) {
    cv::Mat img(96, 160, CV_8UC3, cv::Scalar(0, 0, 0));
    img(cv::Rect(0, 0, 160, 48)).setTo(cv::Scalar(k * 8 % 256, 255 - k * 8 % 256, 128));
    w.write(img);
  }
  return path;
}

TEST(FrameSource, VideoFileStrideKeepsTrueIndicesAndTimes) {
  const auto clip = make_clip(scratch("video"), 20);
  SourceOptions options;
  options.stride = 3;
  auto src = open_source(clip.string(), options);
  ASSERT_TRUE(src) << src.error().message;
  EXPECT_DOUBLE_EQ((*src)->info().fps, 25.0);
  EXPECT_EQ((*src)->info().frame_count, 20);
  EXPECT_EQ((*src)->info().width, 160);
  std::vector<std::int64_t> indices;
  std::vector<double> times;
  while (true) {
    auto f = (*src)->next();
    ASSERT_TRUE(f) << f.error().message;
    if (!*f) break;
    indices.push_back((*f)->index);
    times.push_back((*f)->time_sec);
    // Frame k's top half encodes k: the decoded frame really is frame k, not the k-th processed one.
    const cv::Vec3b px = (*f)->image.at<cv::Vec3b>(10, 80);
    EXPECT_NEAR(px[0], static_cast<double>((*f)->index * 8 % 256), 12) << "frame " << (*f)->index;
  }
  EXPECT_EQ(indices, (std::vector<std::int64_t>{0, 3, 6, 9, 12, 15, 18}));
  for (std::size_t i = 0; i < times.size(); ++i) EXPECT_NEAR(times[i], static_cast<double>(indices[i]) / 25.0, 1e-3);
}

TEST(FrameSource, ImageFolderIsSortedAndTimedByFps) {
  const auto dir = scratch("folder");
  for (const char* name : {"b.png", "a.png", "c.bmp"}) {
    cv::imwrite((dir / name).string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar(name[0], 0, 0)));
  }
  std::ofstream(dir / "notes.txt") << "ignored";
  SourceOptions options;
  options.folder_fps = 4.0;
  auto src = open_source(dir.string(), options);
  ASSERT_TRUE(src) << src.error().message;
  EXPECT_EQ((*src)->info().frame_count, 3);
  for (int k = 0; k < 3; ++k) {
    auto f = (*src)->next();
    ASSERT_TRUE(f && *f);
    EXPECT_EQ((*f)->index, k);
    EXPECT_DOUBLE_EQ((*f)->time_sec, k / 4.0);
    EXPECT_EQ((*f)->image.at<cv::Vec3b>(0, 0)[0], "abc"[k]);
  }
  auto end = (*src)->next();
  ASSERT_TRUE(end);
  EXPECT_FALSE(*end);
}

TEST(FrameSource, GStreamerPipeline) {
  auto src = open_source(
      "videotestsrc num-buffers=12 ! video/x-raw,width=64,height=48,framerate=30/1 ! "
      "videoconvert ! video/x-raw,format=BGR ! appsink");
  if (!src) GTEST_SKIP() << "GStreamer not usable here: " << src.error().message;
  EXPECT_TRUE((*src)->info().live);
  int n = 0;
  while (true) {
    auto f = (*src)->next();
    ASSERT_TRUE(f) << f.error().message;
    if (!*f) break;
    EXPECT_EQ((*f)->index, n);
    EXPECT_EQ((*f)->image.cols, 64);
    ++n;
  }
  EXPECT_EQ(n, 12);
}

TEST(FrameSource, ErrorsNameTheInput) {
  auto missing = open_source("/no/such/drive.mp4");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/no/such/drive.mp4"), std::string::npos);

  const auto dir = scratch("errors");
  std::ofstream(dir / "empty.mp4").close();
  auto empty = open_source((dir / "empty.mp4").string());
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("empty"), std::string::npos) << empty.error().message;

  std::ofstream(dir / "junk.mp4") << std::string(2048, '\x42');
  auto junk = open_source((dir / "junk.mp4").string());
  ASSERT_FALSE(junk);
  EXPECT_NE(junk.error().message.find("junk.mp4"), std::string::npos) << junk.error().message;

  fs::create_directories(dir / "nofiles");
  auto folder = open_source((dir / "nofiles").string());
  ASSERT_FALSE(folder);
  EXPECT_NE(folder.error().message.find("no images"), std::string::npos) << folder.error().message;

  SourceOptions bad;
  bad.stride = 0;
  EXPECT_FALSE(open_source((dir / "junk.mp4").string(), bad));
}

TEST(FrameSource, CameraThatDoesNotExist) {
  auto cam = open_source("/dev/video97");
  ASSERT_FALSE(cam);
  EXPECT_NE(cam.error().message.find("/dev/video97: cannot open camera"), std::string::npos)
      << cam.error().message;
}

}  // namespace
}  // namespace workzone
