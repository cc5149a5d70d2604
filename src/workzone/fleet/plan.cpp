#include "workzone/fleet/plan.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>

#include "workzone/fleet/checksum.hpp"
#include "workzone/fleet/files.hpp"
#include "workzone/io/frame_source.hpp"
#include "workzone/pipeline/batch.hpp"

namespace workzone::fleet {
namespace fs = std::filesystem;

const VideoEntry* Plan::find(const std::string& id) const {
  const auto it = std::lower_bound(videos.begin(), videos.end(), id,
                                   [](const VideoEntry& v, const std::string& key) { return v.id < key; });
  return it != videos.end() && it->id == id ? &*it : nullptr;
}

std::string video_id(const std::string& relative_path) {
  fs::path p(relative_path);
  std::string s = (p.parent_path() / p.stem()).generic_string();
  while (!s.empty() && s.front() == '/') s.erase(s.begin());
  std::string out;
  for (char c : s) {
    if (c == '/')
      out += "__";
    else
      out += c;
  }
  return out;
}

std::vector<Shard> split_into_shards(const std::vector<VideoEntry>& videos, int shards) {
  const int n = std::clamp(shards, 1, std::max(1, static_cast<int>(videos.size())));
  std::vector<Shard> out(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)].index = i;
  std::vector<const VideoEntry*> order;
  for (const auto& v : videos) order.push_back(&v);
  std::sort(order.begin(), order.end(), [](const VideoEntry* a, const VideoEntry* b) {
    return a->duration_s != b->duration_s ? a->duration_s > b->duration_s : a->id < b->id;
  });
  for (const VideoEntry* v : order) {
    // min_element keeps the first of equal totals: the lowest index.
    auto lightest = std::min_element(
        out.begin(), out.end(), [](const Shard& a, const Shard& b) { return a.duration_s < b.duration_s; });
    lightest->videos.push_back(v->id);
    lightest->duration_s += v->duration_s;
  }
  for (auto& s : out) std::sort(s.videos.begin(), s.videos.end());
  return out;
}

namespace {

struct Found {
  std::string name;  // input-relative (or as written in a manifest)
  fs::path path;     // absolute
};

bool inside(const fs::path& child, const fs::path& parent) {
  auto c = child.begin();
  for (auto p = parent.begin(); p != parent.end(); ++p, ++c) {
    if (c == child.end() || *c != *p) return false;
  }
  return true;
}

Result<std::vector<Found>> find_videos(const fs::path& input, const fs::path& out_dir) {
  std::vector<Found> found;
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    for (auto it = fs::recursive_directory_iterator(input, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const fs::path& p = it->path();
      if (it->is_directory()) {
        // Hidden folders and the fleet's own output are never input.
        if (p.filename().string().starts_with(".") || inside(fs::weakly_canonical(p), out_dir))
          it.disable_recursion_pending();
        continue;
      }
      if (it->is_regular_file() && has_video_extension(p.string()))
        found.push_back({fs::relative(p, input).generic_string(), fs::absolute(p)});
    }
    if (ec) return fail(input.string() + ": cannot list folder: " + ec.message());
    if (found.empty())
      return fail(input.string() + ": no video files (mp4, avi, mov, mkv, webm, m4v) in folder");
  } else if (fs::is_regular_file(input, ec)) {
    std::ifstream in(input);
    if (!in) return fail(input.string() + ": cannot read manifest");
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#') continue;
      const auto last = line.find_last_not_of(" \t\r");
      const std::string entry = line.substr(first, last - first + 1);
      if (!has_video_extension(entry))
        return fail(input.string() + ":" + std::to_string(line_no) + ": '" + entry +
                    "' is not a video file name (mp4, avi, mov, mkv, webm, m4v)");
      const fs::path p = fs::path(entry).is_absolute() ? fs::path(entry) : input.parent_path() / entry;
      found.push_back({fs::path(entry).lexically_normal().generic_string(), p.lexically_normal()});
    }
    if (found.empty()) return fail(input.string() + ": manifest lists no videos");
  } else {
    return fail(input.string() + ": no such folder or manifest file");
  }
  std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.name < b.name; });
  for (std::size_t i = 1; i < found.size(); ++i)
    if (found[i].name == found[i - 1].name)
      return fail(input.string() + ": '" + found[i].name + "' is listed twice");
  return found;
}

/// Annotations of one video: from the given file by name or file name, else from a synth-style sidecar.
std::optional<nlohmann::json> annotations_for(const Found& f, const nlohmann::json& given) {
  const std::string file_name = f.path.filename().string();
  if (given.is_object()) {
    if (given.contains(f.name)) return given[f.name];
    if (given.contains(file_name)) return given[file_name];
  }
  const fs::path sidecar = f.path.parent_path() / "ground_truth.json";
  std::error_code ec;
  if (!fs::is_regular_file(sidecar, ec)) return std::nullopt;
  auto j = read_json_file(sidecar.string());
  if (!j || !j->is_object() || !j->contains(file_name)) return std::nullopt;
  return (*j)[file_name];
}

}  // namespace

nlohmann::json plan_to_json(const Plan& plan) {
  nlohmann::json videos = nlohmann::json::array();
  for (const auto& v : plan.videos) {
    nlohmann::json j = {{"id", v.id},
                        {"name", v.name},
                        {"path", v.path},
                        {"size_bytes", v.size_bytes},
                        {"duration_s", v.duration_s},
                        {"frames", v.frames},
                        {"fps", v.fps},
                        {"sha256", v.sha256},
                        {"ground_truth", v.ground_truth}};
    if (v.duration_estimated) j["duration_estimated"] = true;
    if (!v.probe_error.empty()) j["probe_error"] = v.probe_error;
    videos.push_back(std::move(j));
  }
  nlohmann::json shards = nlohmann::json::array();
  for (const auto& s : plan.shards)
    shards.push_back({{"index", s.index}, {"duration_s", s.duration_s}, {"videos", s.videos}});
  return {{"format", "workzone-fleet-plan"},
          {"version", 1},
          {"input", plan.input},
          {"videos", videos},
          {"shards", shards}};
}

Result<Plan> plan_from_json(const nlohmann::json& j, const std::string& source) {
  try {
    if (j.value("format", "") != "workzone-fleet-plan") return fail(source + ": not a workzone fleet plan");
    if (j.value("version", 0) != 1) return fail(source + ": unsupported plan version");
    Plan plan;
    plan.input = j.at("input").get<std::string>();
    for (const auto& v : j.at("videos")) {
      VideoEntry e;
      e.id = v.at("id").get<std::string>();
      e.name = v.at("name").get<std::string>();
      e.path = v.at("path").get<std::string>();
      e.size_bytes = v.at("size_bytes").get<std::uint64_t>();
      e.duration_s = v.at("duration_s").get<double>();
      e.duration_estimated = v.value("duration_estimated", false);
      e.frames = v.at("frames").get<std::int64_t>();
      e.fps = v.at("fps").get<double>();
      e.sha256 = v.at("sha256").get<std::string>();
      e.probe_error = v.value("probe_error", "");
      e.ground_truth = v.value("ground_truth", false);
      plan.videos.push_back(std::move(e));
    }
    std::sort(plan.videos.begin(), plan.videos.end(),
              [](const VideoEntry& a, const VideoEntry& b) { return a.id < b.id; });
    for (const auto& s : j.at("shards")) {
      Shard shard;
      shard.index = s.at("index").get<int>();
      shard.duration_s = s.at("duration_s").get<double>();
      shard.videos = s.at("videos").get<std::vector<std::string>>();
      for (const auto& id : shard.videos)
        if (!plan.find(id))
          return fail(source + ": shard " + std::to_string(shard.index) + " lists unknown video " + id);
      if (shard.index != static_cast<int>(plan.shards.size()))
        return fail(source + ": shards must be numbered 0, 1, ... in order");
      plan.shards.push_back(std::move(shard));
    }
    if (plan.shards.empty()) return fail(source + ": plan has no shards");
    return plan;
  } catch (const nlohmann::json::exception& e) {
    return fail(source + ": malformed plan (" + e.what() + ")");
  }
}

Result<Plan> read_plan(const std::string& fleet_dir) {
  const std::string path = (fs::path(fleet_dir) / "plan.json").string();
  std::error_code ec;
  if (!fs::exists(path, ec)) return fail(fleet_dir + ": no plan.json (run `workzone fleet plan` first)");
  auto j = read_json_file(path);
  if (!j) return tl::unexpected(j.error());
  return plan_from_json(*j, path);
}

Result<Plan> create_plan(const PlanOptions& options) {
  if (options.out_dir.empty()) return fail("no output folder given (--out)");
  if (options.shards < 0 || options.shards > kMaxShards)
    return fail("--shards must be between 1 and " + std::to_string(kMaxShards));
  std::error_code ec;
  const fs::path input = fs::absolute(options.input, ec).lexically_normal();
  const fs::path out_dir = fs::weakly_canonical(fs::absolute(options.out_dir, ec));
  auto found = find_videos(input, out_dir);
  if (!found) return tl::unexpected(found.error());

  nlohmann::json given_gt;
  if (!options.ground_truth.empty()) {
    auto j = read_json_file(options.ground_truth);
    if (!j) return tl::unexpected(j.error());
    if (!j->is_object())
      return fail(options.ground_truth + ": annotations must be a JSON object {video: {...}}");
    given_gt = std::move(*j);
  }

  Plan plan;
  plan.input = input.string();
  std::map<std::string, std::vector<std::size_t>> by_id;
  for (std::size_t i = 0; i < found->size(); ++i) by_id[video_id((*found)[i].name)].push_back(i);
  nlohmann::json ground_truth = nlohmann::json::object();
  for (const auto& [base_id, indices] : by_id) {
    for (std::size_t i : indices) {
      const Found& f = (*found)[i];
      VideoEntry e;
      e.name = f.name;
      e.path = f.path.string();
      // Two videos differing only in extension keep it in their id.
      e.id = indices.size() == 1 ? base_id : base_id + "_" + f.path.extension().string().substr(1);
      e.size_bytes = fs::is_regular_file(f.path, ec) ? fs::file_size(f.path, ec) : 0;
      if (auto sum = sha256_file(e.path)) {
        e.sha256 = *sum;
        if (auto source = open_source(e.path)) {
          e.fps = (*source)->info().fps;
          e.frames = (*source)->info().frame_count;
          if (e.fps > 0 && e.frames > 0) e.duration_s = static_cast<double>(e.frames) / e.fps;
          if (e.duration_s <= 0) e.duration_estimated = true;
        } else {
          e.probe_error = source.error().message;
        }
      } else {
        e.probe_error = sum.error().message;
      }
      if (auto gt = annotations_for(f, given_gt)) {
        e.ground_truth = true;
        ground_truth[e.eval_key()] = std::move(*gt);
      }
      plan.videos.push_back(std::move(e));
    }
  }
  std::sort(plan.videos.begin(), plan.videos.end(),
            [](const VideoEntry& a, const VideoEntry& b) { return a.id < b.id; });
  for (std::size_t i = 1; i < plan.videos.size(); ++i)
    if (plan.videos[i].id == plan.videos[i - 1].id)
      return fail(plan.videos[i].name + " and " + plan.videos[i - 1].name + " map to the same run folder " +
                  plan.videos[i].id);

  // A container without a frame count: its duration is estimated from its size at the plan's median rate.
  std::vector<double> bytes_per_second;
  for (const auto& v : plan.videos)
    if (!v.duration_estimated && v.duration_s > 0)
      bytes_per_second.push_back(static_cast<double>(v.size_bytes) / v.duration_s);
  if (!bytes_per_second.empty()) {
    std::nth_element(bytes_per_second.begin(), bytes_per_second.begin() + bytes_per_second.size() / 2,
                     bytes_per_second.end());
    const double rate = bytes_per_second[bytes_per_second.size() / 2];
    for (auto& v : plan.videos)
      if (v.duration_estimated && rate > 0) v.duration_s = static_cast<double>(v.size_bytes) / rate;
  }
  const int shards =
      options.shards > 0 ? options.shards : std::min<int>(kMaxShards, static_cast<int>(plan.videos.size()));
  plan.shards = split_into_shards(plan.videos, shards);

  fs::create_directories(out_dir, ec);
  if (ec) return fail(out_dir.string() + ": cannot create folder: " + ec.message());
  const nlohmann::json plan_json = plan_to_json(plan);
  const fs::path plan_path = out_dir / "plan.json";
  if (fs::exists(plan_path, ec)) {
    auto existing = read_json_file(plan_path.string());
    if (existing && *existing == plan_json) return plan;
    return fail(
        plan_path.string() +
        ": this folder already holds a different plan (its runs belong to it); plan into a new folder");
  }
  if (!ground_truth.empty()) {
    if (auto st = write_json_atomic((out_dir / "ground_truth.json").string(), ground_truth); !st)
      return tl::unexpected(st.error());
  }
  if (auto st = write_json_atomic(plan_path.string(), plan_json); !st) return tl::unexpected(st.error());
  return plan;
}

}  // namespace workzone::fleet
