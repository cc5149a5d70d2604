#pragma once
// Per-frame perception as JSON Lines, one object per processed frame:
//   {"frame": 12, "time_sec": 0.4, "detections": [{"class": "Cone", "score": 0.81, "box": [x1, y1, x2, y2]}],
//   "clip": 0.62}
// `clip` is optional. `workzone run --save-perception` writes it; `--replay-perception` reads it back, so the
// temporal stages (and calibration) can re-run without the networks.
#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "workzone/core/result.hpp"
#include "workzone/core/types.hpp"

namespace workzone {

/// Parses one JSONL record; `where` (e.g. "trace.jsonl:12") prefixes error messages.
Result<FramePerception> parse_perception_line(const std::string& line, const std::string& where);
std::string format_perception_line(const FramePerception& perception);

/// Streams a perception file record by record (constant memory for any length).
class PerceptionReader {
 public:
  static Result<PerceptionReader> open(const std::string& path);
  /// The next record, std::nullopt at the end, or an error naming the file and line.
  Result<std::optional<FramePerception>> next();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<std::ifstream> in_;
  std::int64_t line_number_ = 0;
};

/// Reads a whole file (for calibration, which replays the same trace many times).
Result<std::vector<FramePerception>> read_perception_file(const std::string& path);

/// Appends records, flushed per record so nothing already written is lost on a crash.
class PerceptionWriter {
 public:
  static Result<PerceptionWriter> create(const std::string& path);
  Status write(const FramePerception& perception);

 private:
  std::string path_;
  std::unique_ptr<std::ofstream> out_;
};

}  // namespace workzone
