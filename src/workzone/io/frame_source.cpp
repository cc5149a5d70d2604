#include "workzone/io/frame_source.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

namespace workzone {
namespace fs = std::filesystem;
namespace {

bool is_camera_index(const std::string& s) {
  return !s.empty() && s.size() <= 3 &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

/// A cv::VideoCapture-backed source: files, cameras and GStreamer pipelines differ only in how they open
/// and in whether an early end means truncation.
class CaptureSource : public FrameSource {
 public:
  CaptureSource(cv::VideoCapture capture, SourceInfo info, int stride)
      : capture_(std::move(capture)), info_(std::move(info)), stride_(stride) {}

  Result<std::optional<Frame>> next() override {
    // Skipped frames are grabbed, not converted: decoding must still run to keep the stream in sync.
    while (next_index_ % stride_ != 0) {
      if (!capture_.grab()) return end_of_stream();
      ++next_index_;
    }
    Frame frame;
    if (!capture_.read(frame.image) || frame.image.empty()) return end_of_stream();
    frame.index = next_index_++;
    frame.time_sec = timestamp(frame.index);
    last_time_ = frame.time_sec;
    return std::optional<Frame>(std::move(frame));
  }

  const SourceInfo& info() const override { return info_; }

 private:
  double timestamp(std::int64_t index) {
    const double pos_ms = capture_.get(cv::CAP_PROP_POS_MSEC);
    const double nominal = info_.fps > 0 ? static_cast<double>(index) / info_.fps : 0.0;
    if (info_.live || !std::isfinite(pos_ms) || pos_ms < 0) return nominal;
    // Container timestamps when they advance; some demuxers report 0 or repeat values, so fall back.
    const double t = pos_ms / 1000.0;
    if (index > 0 && t <= last_time_) return std::max(nominal, last_time_ + 1e-6);
    return t;
  }

  Result<std::optional<Frame>> end_of_stream() {
    // A file that stops well before the frame count its container promises is truncated or corrupt.
    // Containers may over-count by a frame or two, hence the slack.
    if (!info_.live && info_.frame_count > 0) {
      const auto slack = std::max<std::int64_t>(2, info_.frame_count / 100);
      if (next_index_ + slack < info_.frame_count) {
        return fail(info_.path + ": video is truncated or corrupt: decoding stopped at frame " +
                    std::to_string(next_index_) + " of " + std::to_string(info_.frame_count));
      }
    }
    return std::optional<Frame>();
  }

  cv::VideoCapture capture_;
  SourceInfo info_;
  int stride_;
  std::int64_t next_index_ = 0;
  double last_time_ = -1.0;
};

class ImageFolderSource : public FrameSource {
 public:
  ImageFolderSource(std::vector<fs::path> files, SourceInfo info, int stride)
      : files_(std::move(files)), info_(std::move(info)), stride_(stride) {}

  Result<std::optional<Frame>> next() override {
    while (next_index_ < static_cast<std::int64_t>(files_.size()) && next_index_ % stride_ != 0)
      ++next_index_;
    if (next_index_ >= static_cast<std::int64_t>(files_.size())) return std::optional<Frame>();
    const fs::path& file = files_[static_cast<std::size_t>(next_index_)];
    Frame frame;
    frame.image = cv::imread(file.string(), cv::IMREAD_COLOR);
    if (frame.image.empty()) return fail(file.string() + ": cannot decode image");
    frame.index = next_index_++;
    frame.time_sec = static_cast<double>(frame.index) / info_.fps;
    return std::optional<Frame>(std::move(frame));
  }
  const SourceInfo& info() const override { return info_; }

 private:
  std::vector<fs::path> files_;
  SourceInfo info_;
  int stride_;
  std::int64_t next_index_ = 0;
};

Result<std::unique_ptr<FrameSource>> open_folder(const std::string& spec, const SourceOptions& options) {
  static const std::vector<std::string> kExtensions = {".png", ".jpg",  ".jpeg", ".bmp",
                                                       ".tif", ".tiff", ".webp"};
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(spec)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (std::find(kExtensions.begin(), kExtensions.end(), ext) != kExtensions.end())
      files.push_back(entry.path());
  }
  if (files.empty()) return fail(spec + ": folder contains no images (png, jpg, bmp, tif, webp)");
  std::sort(files.begin(), files.end());
  cv::Mat first = cv::imread(files.front().string(), cv::IMREAD_COLOR);
  if (first.empty()) return fail(files.front().string() + ": cannot decode image");
  SourceInfo info{"image folder " + spec,
                  spec,
                  options.folder_fps,
                  static_cast<std::int64_t>(files.size()),
                  first.cols,
                  first.rows,
                  false};
  return std::unique_ptr<FrameSource>(
      std::make_unique<ImageFolderSource>(std::move(files), info, options.stride));
}

Result<std::unique_ptr<FrameSource>> open_capture(cv::VideoCapture capture, SourceInfo info, int stride) {
  info.fps = capture.get(cv::CAP_PROP_FPS);
  if (!std::isfinite(info.fps) || info.fps <= 0 || info.fps > 1000) info.fps = info.live ? 30.0 : 0.0;
  info.width = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_WIDTH));
  info.height = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  if (!info.live) {
    const double count = capture.get(cv::CAP_PROP_FRAME_COUNT);
    info.frame_count = std::isfinite(count) && count > 0 ? static_cast<std::int64_t>(count) : -1;
  }
  return std::unique_ptr<FrameSource>(
      std::make_unique<CaptureSource>(std::move(capture), std::move(info), stride));
}

}  // namespace

Result<std::unique_ptr<FrameSource>> open_source(const std::string& spec, const SourceOptions& options) {
  if (options.stride < 1) return fail("stride must be >= 1 (got " + std::to_string(options.stride) + ")");
  if (!(options.folder_fps > 0)) return fail("image-folder fps must be > 0");
  if (spec.empty()) return fail("no input given");

  if (is_camera_index(spec) || spec.rfind("/dev/video", 0) == 0) {
    cv::VideoCapture cap;
    if (is_camera_index(spec)) {
      cap.open(std::stoi(spec), cv::CAP_V4L2);
    } else {
      cap.open(spec, cv::CAP_V4L2);
    }
    if (!cap.isOpened()) return fail(spec + ": cannot open camera");
    return open_capture(std::move(cap), SourceInfo{"camera " + spec, spec, 0, -1, 0, 0, true},
                        options.stride);
  }
  if (spec.find('!') != std::string::npos) {
    cv::VideoCapture cap(spec, cv::CAP_GSTREAMER);
    if (!cap.isOpened())
      return fail("GStreamer pipeline could not be opened (it must end in appsink): " + spec);
    return open_capture(std::move(cap), SourceInfo{"GStreamer pipeline", spec, 0, -1, 0, 0, true},
                        options.stride);
  }
  std::error_code ec;
  if (fs::is_directory(spec, ec)) return open_folder(spec, options);
  if (!fs::exists(spec, ec)) return fail(spec + ": no such file or directory");
  if (!fs::is_regular_file(spec, ec)) return fail(spec + ": not a regular file");
  if (fs::file_size(spec, ec) == 0) return fail(spec + ": video file is empty");

  cv::VideoCapture cap(spec, cv::CAP_FFMPEG);
  if (!cap.isOpened()) return fail(spec + ": cannot open video (unsupported format or corrupt file)");
  auto source = open_capture(std::move(cap), SourceInfo{"video file " + spec, spec, 0, -1, 0, 0, false},
                             options.stride);
  if (source && ((*source)->info().width <= 0 || (*source)->info().height <= 0)) {
    return fail(spec + ": video has no decodable video stream");
  }
  if (source && (*source)->info().fps <= 0) {
    return fail(spec + ": video reports no frame rate; cannot time frames");
  }
  return source;
}

}  // namespace workzone
