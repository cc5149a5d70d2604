#include "workzone/fleet/fleet_dir.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "workzone/fleet/checksum.hpp"
#include "workzone/fleet/files.hpp"
#include "workzone/pipeline/batch.hpp"

namespace workzone::fleet {
namespace fs = std::filesystem;

namespace {
std::string join(const std::string& root, const std::string& rel) { return (fs::path(root) / rel).string(); }
}  // namespace

std::string FleetDir::plan() const { return join(root, "plan.json"); }
std::string FleetDir::ground_truth() const { return join(root, "ground_truth.json"); }
std::string FleetDir::settings() const { return join(root, "settings.json"); }
std::string FleetDir::config() const { return join(root, "config.yaml"); }
std::string FleetDir::runs() const { return join(root, "runs"); }
std::string FleetDir::run(const std::string& id) const { return join(runs(), id); }
std::string FleetDir::marker(const std::string& id) const { return join(run(id), "fleet_done.json"); }
std::string FleetDir::work(const std::string& id) const { return join(join(root, "work"), id); }
std::string FleetDir::lock(const std::string& id) const { return join(join(root, "locks"), id + ".lock"); }
std::string FleetDir::failed(const std::string& id) const { return join(join(root, "failed"), id + ".json"); }
std::string FleetDir::failed_run(const std::string& id) const { return join(join(root, "failed"), id); }
std::string FleetDir::completions_log() const { return join(root, "completions.log"); }
std::string FleetDir::submissions() const { return join(root, "submissions"); }
std::string FleetDir::submission(int k) const { return join(submissions(), std::to_string(k)); }
std::string FleetDir::batch_summary() const { return join(root, "batch_summary.json"); }
std::string FleetDir::eval() const { return join(root, "eval"); }
std::string FleetDir::feed() const { return join(root, "feed.geojson"); }

std::string RunSettings::identity() const {
  const nlohmann::json j = {{"config", config_yaml ? nlohmann::json(*config_yaml) : nlohmann::json(nullptr)},
                            {"speed_mode", speed_mode},
                            {"stride", stride}};
  return sha256_string(j.dump());
}

nlohmann::json settings_to_json(const RunSettings& s) {
  return {{"config", s.config_yaml ? nlohmann::json("config.yaml") : nlohmann::json(nullptr)},
          {"config_source", s.config_source},
          {"speed_mode", s.speed_mode},
          {"stride", s.stride},
          {"identity", s.identity()}};
}

Result<std::optional<RunSettings>> read_settings(const FleetDir& dir) {
  std::error_code ec;
  if (!fs::exists(dir.settings(), ec)) return std::optional<RunSettings>();
  auto j = read_json_file(dir.settings());
  if (!j) return tl::unexpected(j.error());
  RunSettings s;
  try {
    s.config_source = j->value("config_source", "");
    s.speed_mode = j->at("speed_mode").get<std::string>();
    s.stride = j->at("stride").get<int>();
    if (!j->at("config").is_null()) {
      auto text = read_text_file(dir.config());
      if (!text) return fail(dir.config() + ": cannot read (settings.json names it)");
      s.config_yaml = std::move(*text);
    }
    if (j->value("identity", "") != s.identity())
      return fail(dir.settings() + ": does not match " + dir.config() + " (was config.yaml edited?)");
  } catch (const nlohmann::json::exception& e) {
    return fail(dir.settings() + ": malformed (" + e.what() + ")");
  }
  return std::optional<RunSettings>(std::move(s));
}

Status write_settings(const FleetDir& dir, const RunSettings& s) {
  if (s.config_yaml) {
    if (auto st = write_file_atomic(dir.config(), *s.config_yaml); !st) return st;
  }
  return write_json_atomic(dir.settings(), settings_to_json(s));
}

Result<Config> settings_config(const FleetDir& dir, const RunSettings& s) {
  if (!s.config_yaml) return Config{};
  return parse_config(*s.config_yaml, dir.config());
}

const char* to_string(VideoState s) {
  switch (s) {
    case VideoState::kDone:
      return "done";
    case VideoState::kFailed:
      return "failed";
    case VideoState::kRunning:
      return "running";
    case VideoState::kMissing:
      return "missing";
  }
  return "missing";
}

Result<std::optional<VideoLock>> VideoLock::try_acquire(const FleetDir& dir, const std::string& id) {
  const std::string path = dir.lock(id);
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return fail(path + ": cannot open lock file (" + std::strerror(errno) + ")");
  struct flock fl {};
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;
  if (fcntl(fd, F_OFD_SETLK, &fl) != 0) {
    const int e = errno;
    close(fd);
    if (e == EAGAIN || e == EACCES) return std::optional<VideoLock>();
    return fail(path + ": cannot lock (" + std::strerror(e) + ")");
  }
  return std::optional<VideoLock>(VideoLock(fd));
}

VideoLock::VideoLock(VideoLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
VideoLock& VideoLock::operator=(VideoLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}
VideoLock::~VideoLock() {
  if (fd_ >= 0) close(fd_);
}

bool video_locked(const FleetDir& dir, const std::string& id) {
  const int fd = open(dir.lock(id).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  struct flock fl {};
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;
  const bool locked = fcntl(fd, F_OFD_GETLK, &fl) == 0 && fl.l_type != F_UNLCK;
  close(fd);
  return locked;
}

std::vector<std::string> unfinished_runs(const FleetDir& dir, const std::string& id) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir.work(id), ec)) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

VideoStatus video_status(const FleetDir& dir, const VideoEntry& video, const std::string& settings_identity,
                         bool check_lock) {
  VideoStatus st;
  std::error_code ec;
  if (fs::exists(dir.marker(video.id), ec)) {
    auto marker = read_json_file(dir.marker(video.id));
    if (marker && marker->is_object() && marker->value("sha256", "") == video.sha256 &&
        marker->value("settings", "") == settings_identity && run_is_complete(dir.run(video.id))) {
      st.state = VideoState::kDone;
      st.marker = std::move(*marker);
      return st;
    }
  }
  if (check_lock && video_locked(dir, video.id)) {
    st.state = VideoState::kRunning;
    st.reason = "running";
    return st;
  }
  if (fs::exists(dir.failed(video.id), ec)) {
    auto failure = read_json_file(dir.failed(video.id));
    if (failure && failure->is_object() && failure->value("settings", "") == settings_identity) {
      st.state = VideoState::kFailed;
      st.reason = failure->value("reason", "unknown");
      st.failure = std::move(*failure);
      return st;
    }
  }
  st.state = VideoState::kMissing;
  const auto left = unfinished_runs(dir, video.id);
  st.reason = left.empty() ? "not run yet"
                           : "interrupted: an unfinished run is left in work/" + video.id + "/" +
                                 fs::path(left.back()).filename().string();
  return st;
}

std::map<std::string, VideoStatus> fleet_status(const FleetDir& dir, const Plan& plan,
                                                const std::string& settings_identity) {
  std::map<std::string, VideoStatus> out;
  for (const auto& v : plan.videos) out[v.id] = video_status(dir, v, settings_identity);
  return out;
}

std::map<int, nlohmann::json> read_submissions(const FleetDir& dir) {
  std::map<int, nlohmann::json> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir.submissions(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    auto j = read_json_file((e.path() / "submission.json").string());
    if (j && j->is_object()) out[std::stoi(name)] = std::move(*j);
  }
  return out;
}

}  // namespace workzone::fleet
