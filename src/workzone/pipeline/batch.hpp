#pragma once
// Batch runs over a folder of recorded drives: one output folder per video, resumable, parallel, and a
// broken video never stops the batch.
#include <functional>
#include <string>
#include <vector>

#include "workzone/pipeline/runner.hpp"

namespace workzone {

/// Whether the file name ends in a video extension (mp4, avi, mov, mkv, webm, m4v; any case).
bool has_video_extension(const std::string& path);

/// Video files (mp4, avi, mov, mkv, webm) directly in `dir`, sorted; empty when there are none.
std::vector<std::string> list_videos(const std::string& dir);

/// Whether out_dir holds a finished run: its summary.json parses and says "complete": true.
bool run_is_complete(const std::string& out_dir);

struct BatchOptions {
  RunOptions run;  // input and out_dir are per video; the rest applies to every video
  int jobs = 2;    // videos processed at once (one detector each)
};

struct BatchResult {
  int done = 0;                                             // processed now
  int skipped = 0;                                          // already complete from an earlier run
  std::vector<std::pair<std::string, std::string>> failed;  // video, error
};

using BatchProgress = std::function<void(int finished, int total, const std::string& video)>;

/// Runs every video of `dir` into out_dir/<stem>/ and writes out_dir/batch_summary.json.
Result<BatchResult> run_batch(const Config& config, const std::string& dir, const BatchOptions& options,
                              const BatchProgress& progress = {});

}  // namespace workzone
