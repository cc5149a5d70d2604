#pragma once
// Frame sources: video file, image folder, camera, GStreamer pipeline. Every frame carries its true index
// in the source and a timestamp in seconds (the container's when it has one), also when a stride skips
// frames.
#include <memory>
#include <optional>
#include <string>

#include "workzone/core/result.hpp"
#include "workzone/core/types.hpp"

namespace workzone {

struct SourceInfo {
  std::string description;        // e.g. "video file clip.mp4"
  std::string path;               // what was opened (file, folder, device or pipeline)
  double fps = 0.0;               // nominal rate; 0 when unknown
  std::int64_t frame_count = -1;  // -1 for live or unknown-length sources
  int width = 0;
  int height = 0;
  bool live = false;  // a camera or network stream: never block the loop on slow stages
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame, std::nullopt at a clean end, or an error (unreadable, truncated or corrupt input).
  virtual Result<std::optional<Frame>> next() = 0;
  virtual const SourceInfo& info() const = 0;
};

struct SourceOptions {
  int stride = 1;            // process every k-th frame; indices and times stay the source's
  double folder_fps = 30.0;  // timestamps for image folders, which have none
};

/// Opens `spec`: a camera index ("0") or /dev/videoN; a GStreamer pipeline (contains '!'); a folder of
/// images (sorted by name); otherwise a video file.
Result<std::unique_ptr<FrameSource>> open_source(const std::string& spec, const SourceOptions& options = {});

}  // namespace workzone
