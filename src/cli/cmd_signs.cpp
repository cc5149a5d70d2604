// `workzone signs`: law-aware text readings of still photographs or sign crops, as JSON Lines.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <regex>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/commands.hpp"
#include "workzone/speed/sign_reader.hpp"

namespace workzone::cli {
namespace {

struct SignsOptions {
  std::vector<std::string> inputs;
  bool crop = false;
  std::string model_dir;
  int det_max_side = 960;
  int threads = 2;
};

std::vector<std::filesystem::path> list_images(const std::vector<std::string>& inputs, std::string& error) {
  static const std::set<std::string> kExt{".jpg", ".jpeg", ".png", ".bmp", ".webp", ".tif", ".tiff"};
  std::vector<std::filesystem::path> out;
  for (const auto& in : inputs) {
    const std::filesystem::path p(in);
    if (std::filesystem::is_directory(p)) {
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::directory_iterator(p)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
        if (e.is_regular_file() && kExt.count(ext)) files.push_back(e.path());
      }
      std::sort(files.begin(), files.end());
      out.insert(out.end(), files.begin(), files.end());
    } else if (std::filesystem::is_regular_file(p)) {
      out.push_back(p);
    } else {
      error = "no such image or folder: " + in;
      return {};
    }
  }
  return out;
}

nlohmann::json reading_json(const SignReading& r) {
  nlohmann::json j;
  j["text"] = r.text;
  j["normalized"] = r.parsed.normalized;
  j["class"] = to_string(r.parsed.cls);
  j["value_mph"] = r.parsed.value_mph ? nlohmann::json(*r.parsed.value_mph) : nlohmann::json(nullptr);
  j["confidence"] = std::round(double{r.confidence} * 1000.0) / 1000.0;
  // The value's weakest character: a reading's mean can be high while one digit was a guess.
  if (r.parsed.value_mph)
    j["value_confidence"] = std::round(double{r.parsed.value_confidence} * 1000.0) / 1000.0;
  j["box"] = {std::lround(r.box.x), std::lround(r.box.y), std::lround(r.box.width),
              std::lround(r.box.height)};
  j["colour"] = to_string(r.colour);
  if (r.parsed.cue != ZoneCue::kNone) j["cue"] = to_string(r.parsed.cue);
  if (!r.parsed.condition.empty()) j["condition"] = r.parsed.condition;
  if (!r.parsed.rejected_values.empty()) j["rejected_values"] = r.parsed.rejected_values;
  j["reason"] = r.parsed.reason;
  return j;
}

void run_signs(const SignsOptions& opt) {
  std::string error;
  const auto images = list_images(opt.inputs, error);
  if (!error.empty()) {
    std::cerr << "workzone: " << error << "\n";
    set_exit_code(2);
    return;
  }
  auto runtime = InferenceRuntime::create();
  if (!runtime) {
    std::cerr << "workzone: " << runtime.error().message << "\n";
    set_exit_code(2);
    return;
  }
  OcrConfig config;
  config.model_dir = opt.model_dir;
  config.det_max_side = opt.det_max_side;
  config.threads = opt.threads;
  auto ocr = Ocr::load(*runtime, config);
  if (!ocr) {
    std::cerr << "workzone: " << ocr.error().message << "\n";
    set_exit_code(2);
    return;
  }
  SignReader reader(*ocr, config);
  // File names like 12-45.jpg carry the expected value (the shared crops); count exact reads when present.
  const std::regex expected_re(R"(^\d+-(\d+)$)");
  int unreadable = 0, with_limit = 0, labelled = 0, exact = 0, wrong = 0;
  double total_ms = 0;
  for (const auto& path : images) {
    nlohmann::json line;
    line["image"] = path.string();
    const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (image.empty()) {
      line["error"] = "cannot decode image";
      std::cout << line.dump() << "\n";
      ++unreadable;
      continue;
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<SignReading> readings;
    if (opt.crop) {
      auto r = reader.read_crop(image, SignKind::kR2_1);
      if (r)
        readings.push_back(std::move(*r));
      else
        error = r.error().message;
    } else {
      auto r = reader.read_photo(image);
      if (r)
        readings = std::move(*r);
      else
        error = r.error().message;
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    total_ms += ms;
    if (!error.empty()) {
      std::cerr << "workzone: " << path.string() << ": " << error << "\n";
      set_exit_code(2);
      return;
    }
    nlohmann::json list = nlohmann::json::array();
    const SignReading* best = nullptr;
    for (const auto& r : readings) {
      list.push_back(reading_json(r));
      if (r.parsed.cls == ReadingClass::kRegulatory && (!best || r.confidence > best->confidence)) best = &r;
    }
    line["readings"] = list;
    line["speed_limit_mph"] = best ? nlohmann::json(*best->parsed.value_mph) : nlohmann::json(nullptr);
    line["ms"] = std::round(ms * 10.0) / 10.0;
    std::smatch m;
    const std::string stem = path.stem().string();
    if (std::regex_match(stem, m, expected_re)) {
      const int expected = std::stoi(m[1].str());
      line["expected_mph"] = expected;
      ++labelled;
      if (best && *best->parsed.value_mph == expected)
        ++exact;
      else if (best)
        ++wrong;
    }
    if (best) ++with_limit;
    std::cout << line.dump() << "\n";
  }
  nlohmann::json summary;
  summary["images"] = images.size();
  summary["unreadable"] = unreadable;
  summary["with_speed_limit"] = with_limit;
  summary["mean_ms"] =
      images.empty() ? 0.0 : std::round(total_ms / static_cast<double>(images.size()) * 10) / 10;
  if (labelled > 0) {
    summary["labelled"] = labelled;
    summary["exact"] = exact;
    summary["wrong_value"] = wrong;
    summary["exact_accuracy"] = static_cast<double>(exact) / labelled;
  }
  std::cout << nlohmann::json{{"summary", summary}}.dump() << "\n";
}

}  // namespace

void add_signs_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("signs", "Read speed-limit and work-zone sign text in photographs (JSON Lines)");
  auto opt = std::make_shared<SignsOptions>();
  cmd->add_option("inputs", opt->inputs, "Images or folders of images")->required();
  cmd->add_flag("--crop", opt->crop,
                "Each image is one white regulatory (R2-1) sign crop: a bare numeral counts as its limit");
  cmd->add_option("--model-dir", opt->model_dir, "PP-OCR model folder (default: .deps/models/ppocr)");
  cmd->add_option("--det-max-side", opt->det_max_side, "Text-detection long side in pixels")
      ->check(CLI::Range(32, 4096));
  cmd->add_option("--threads", opt->threads, "ONNX Runtime threads")->check(CLI::Range(1, 64));
  cmd->callback([opt] { run_signs(*opt); });
}

}  // namespace workzone::cli
