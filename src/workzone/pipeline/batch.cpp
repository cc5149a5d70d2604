#include "workzone/pipeline/batch.hpp"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

namespace workzone {
namespace fs = std::filesystem;

bool has_video_extension(const std::string& path) {
  static const char* kExtensions[] = {".mp4", ".avi", ".mov", ".mkv", ".webm", ".m4v"};
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return std::any_of(std::begin(kExtensions), std::end(kExtensions), [&](const char* e) { return ext == e; });
}

std::vector<std::string> list_videos(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && has_video_extension(entry.path().string()))
      out.push_back(entry.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool run_is_complete(const std::string& out_dir) {
  std::ifstream in(fs::path(out_dir) / "summary.json");
  if (!in) return false;
  try {
    const auto summary = nlohmann::json::parse(in);
    return summary.is_object() && summary.value("complete", false);
  } catch (const nlohmann::json::exception&) {
    return false;  // a half-written summary means the run did not finish
  }
}

Result<BatchResult> run_batch(const Config& config, const std::string& dir, const BatchOptions& options,
                              const BatchProgress& progress) {
  const auto videos = list_videos(dir);
  if (videos.empty()) return fail(dir + ": no video files (mp4, avi, mov, mkv, webm) in folder");
  if (!options.run.replay_perception.empty())
    return fail("--replay-perception takes one trace, not a folder of videos");
  std::error_code ec;
  fs::create_directories(options.run.out_dir, ec);
  if (ec) return fail(options.run.out_dir + ": cannot create output directory: " + ec.message());

  BatchResult result;
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  int finished = 0;
  const auto worker = [&] {
    for (std::size_t i = next++; i < videos.size(); i = next++) {
      const fs::path video = videos[i];
      const fs::path out = fs::path(options.run.out_dir) / video.stem();
      bool skipped = false;
      std::optional<std::string> error;
      if (run_is_complete(out.string())) {
        skipped = true;
      } else {
        RunOptions run = options.run;
        run.input = video.string();
        run.out_dir = out.string();
        run.save_perception.clear();
        auto summary = run_pipeline(config, run);
        if (!summary) error = summary.error().message;
      }
      std::lock_guard<std::mutex> lock(mutex);
      if (skipped) {
        ++result.skipped;
      } else if (error) {
        result.failed.emplace_back(video.string(), *error);
      } else {
        ++result.done;
      }
      ++finished;
      if (progress) progress(finished, static_cast<int>(videos.size()), video.filename().string());
    }
  };
  std::vector<std::thread> threads;
  const int jobs = std::clamp(options.jobs, 1, static_cast<int>(videos.size()));
  for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
  for (auto& t : threads) t.join();

  nlohmann::json failed = nlohmann::json::array();
  for (const auto& [video, message] : result.failed) failed.push_back({{"video", video}, {"error", message}});
  nlohmann::json summary = {
      {"videos", videos.size()}, {"done", result.done}, {"skipped", result.skipped}, {"failed", failed}};
  std::ofstream(fs::path(options.run.out_dir) / "batch_summary.json") << summary.dump(2) << '\n';
  return result;
}

}  // namespace workzone
