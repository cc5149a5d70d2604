// `workzone calibrate` and `workzone ablate`: temporal parameters on replayed perception traces.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "workzone/config/config.hpp"
#include "workzone/eval/calibrate.hpp"
#include "workzone/eval/plots.hpp"

namespace workzone::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json opt_json(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json score_json(const eval::Score& s) {
  return {{"event_f1", opt_json(s.metrics.event_f1)},
          {"event_precision", opt_json(s.metrics.event_precision)},
          {"event_recall", opt_json(s.metrics.event_recall)},
          {"false_activations_per_hour", s.metrics.false_activations_per_hour},
          {"false_activation_onsets_per_hour", s.metrics.false_activation_onsets_per_hour},
          {"flicker_per_min", s.metrics.flicker_per_min},
          {"gt_flicker_per_min", s.metrics.gt_flicker_per_min},
          {"objective", s.objective},
          {"feasible", s.feasible}};
}

json params_json(const TemporalConfig& c) {
  return {{"ema_beta", c.fusion.ema_beta},
          {"clip_gate", c.fusion.clip_gate},
          {"yolo_weight", c.fusion.yolo_weight},
          {"approach_threshold", c.state_machine.approach_threshold},
          {"entry_threshold", c.state_machine.entry_threshold},
          {"exit_threshold", c.state_machine.exit_threshold},
          {"outside_confirm_s", c.state_machine.outside_confirm_s},
          {"approach_timeout_s", c.state_machine.approach_timeout_s}};
}

std::string f1_text(const eval::Score& s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "F1 %.4f, %.2f FA/h, %.2f changes/min", s.metrics.event_f1.value_or(0.0),
                s.metrics.false_activations_per_hour, s.metrics.flicker_per_min);
  return buf;
}

// Calibration and ablation replay traces, which may come from any detector: `preset: auto` means the
// paper's values here, as in `workzone run --replay-perception`.
Result<Config> base_config(const std::string& path) {
  Result<Config> config = path.empty() ? Result<Config>(Config{}) : load_config(path);
  if (config) apply_preset(*config, /*replaying_perception=*/true);
  return config;
}

Status write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) return fail(p.string() + ": cannot write");
  return {};
}

struct CalibrateArgs {
  std::string gt;
  std::string traces;
  std::string out;
  std::string config;
  eval::CalibrationOptions options;
};

int run_calibrate(CalibrateArgs a) {
  auto config = base_config(a.config);
  if (!config) return std::cerr << "workzone: " << config.error().message << "\n", 2;
  auto clips = eval::load_replay_dataset(a.gt, a.traces);
  if (!clips) return std::cerr << "workzone: " << clips.error().message << "\n", 2;
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) return std::cerr << "workzone: " << a.out << ": cannot create directory\n", 2;
  std::size_t frames = 0;
  for (const auto& c : *clips) frames += c.frames.size();
  std::cout << "calibrating on " << clips->size() << " clips (" << frames << " frames), " << a.options.threads
            << " threads\n";
  const auto result = eval::calibrate(
      config->temporal, *clips, a.options, [](int done, int total, const eval::Candidate& best) {
        std::cout << "  [" << done << "/" << total << "] best: " << f1_text(best.train)
                  << (best.train.feasible ? "" : " (infeasible)") << "\n"
                  << std::flush;
      });
  std::cout << "train (" << result.train.size() << " clips): default " << f1_text(result.baseline.train)
            << "\n"
            << "                 best    " << f1_text(result.best.train) << "\n";
  if (!result.holdout.empty()) {
    std::cout << "held-out (" << result.holdout.size() << " clips): default "
              << f1_text(result.baseline_holdout) << "\n                    best    "
              << f1_text(result.best_holdout) << "\n";
  }
  Config best = *config;
  best.temporal = result.best.config;
  if (auto st = write_text(fs::path(a.out) / "best_config.yaml", config_to_yaml(best)); !st) {
    return std::cerr << "workzone: " << st.error().message << "\n", 2;
  }
  json rows = json::array();
  std::vector<eval::ParetoPoint> points;
  for (std::size_t i = 0; i < result.all.size(); ++i) {
    const auto& c = result.all[i];
    json row = params_json(c.config);
    row["candidate"] = i;
    const json score = score_json(c.train);
    for (const auto& [k, v] : score.items()) row[k] = v;
    rows.push_back(row);
    points.push_back(
        {c.train.metrics.false_activations_per_hour, c.train.metrics.event_f1.value_or(0.0), false});
  }
  points.push_back({result.best.train.metrics.false_activations_per_hour,
                    result.best.train.metrics.event_f1.value_or(0.0), true});
  json summary = {
      {"clips_train", result.train.size()},
      {"clips_holdout", result.holdout.size()},
      {"default_train_event_f1", opt_json(result.baseline.train.metrics.event_f1)},
      {"best_train_event_f1", opt_json(result.best.train.metrics.event_f1)},
      {"best_train_false_activations_per_hour", result.best.train.metrics.false_activations_per_hour},
      {"max_false_activations_per_hour", a.options.objective.max_false_activations_per_hour}};
  if (!result.holdout.empty()) {
    summary["default_holdout_event_f1"] = opt_json(result.baseline_holdout.metrics.event_f1);
    summary["best_holdout_event_f1"] = opt_json(result.best_holdout.metrics.event_f1);
    summary["best_holdout_false_activations_per_hour"] =
        result.best_holdout.metrics.false_activations_per_hour;
    const double gain_train =
        result.best.train.metrics.event_f1.value_or(0) - result.baseline.train.metrics.event_f1.value_or(0);
    const double gain_hold = result.best_holdout.metrics.event_f1.value_or(0) -
                             result.baseline_holdout.metrics.event_f1.value_or(0);
    summary["holdout_gain_kept"] = gain_train > 0 ? json(gain_hold / gain_train) : json(nullptr);
  }
  json doc = {{"summary", summary},
              {"best", params_json(result.best.config)},
              {"rows", rows},
              {"train", json::array()},
              {"holdout", json::array()}};
  for (const auto i : result.train) doc["train"].push_back((*clips)[i].video);
  for (const auto i : result.holdout) doc["holdout"].push_back((*clips)[i].video);
  if (auto st = write_text(fs::path(a.out) / "calibration.json", doc.dump(2) + "\n"); !st) {
    return std::cerr << "workzone: " << st.error().message << "\n", 2;
  }
  const auto png = eval::plot_pareto(points, a.options.objective.max_false_activations_per_hour,
                                     "Calibration: event F1 vs false activations per hour (train)");
  if (auto st = eval::write_png(png, (fs::path(a.out) / "pareto.png").string()); !st) {
    return std::cerr << "workzone: " << st.error().message << "\n", 2;
  }
  std::cout << "wrote " << (fs::path(a.out) / "best_config.yaml").string()
            << ", calibration.json, pareto.png\n";
  return 0;
}

struct AblateArgs {
  std::string gt;
  std::string traces;
  std::string out;
  std::string config;
  eval::Objective objective;
};

int run_ablate(const AblateArgs& a) {
  auto config = base_config(a.config);
  if (!config) return std::cerr << "workzone: " << config.error().message << "\n", 2;
  auto clips = eval::load_replay_dataset(a.gt, a.traces);
  if (!clips) return std::cerr << "workzone: " << clips.error().message << "\n", 2;
  const auto rows = eval::ablate(config->temporal, *clips, a.objective);
  std::string md =
      "| Configuration | Event F1 | FP Rate (hr^-1) | Event P | Event R | Changes/min | Notes |\n"
      "|---|---|---|---|---|---|---|\n";
  json j_rows = json::array();
  for (const auto& r : rows) {
    char line[512];
    const auto& m = r.score.metrics;
    std::snprintf(line, sizeof line, "| %s | %.1f%% | %.1f | %.3f | %.3f | %.2f | %s |\n", r.name.c_str(),
                  100.0 * m.event_f1.value_or(0.0), m.false_activations_per_hour,
                  m.event_precision.value_or(0.0), m.event_recall.value_or(0.0), m.flicker_per_min,
                  r.notes.c_str());
    md += line;
    json row = {{"configuration", r.name}, {"notes", r.notes}};
    const json score = score_json(r.score);
    for (const auto& [k, v] : score.items()) row[k] = v;
    j_rows.push_back(row);
  }
  std::cout << "ablation on " << clips->size() << " clips\n" << md;
  if (!a.out.empty()) {
    std::error_code ec;
    fs::create_directories(a.out, ec);
    if (auto st = write_text(fs::path(a.out) / "ablation.md", md); !st) {
      return std::cerr << "workzone: " << st.error().message << "\n", 2;
    }
    if (auto st = write_text(fs::path(a.out) / "ablation.json", json{{"rows", j_rows}}.dump(2) + "\n"); !st) {
      return std::cerr << "workzone: " << st.error().message << "\n", 2;
    }
  }
  return 0;
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "calibrate",
      "Search temporal parameters on replayed perception: max event F1 with <= N false activations/hour");
  auto a = std::make_shared<CalibrateArgs>();
  a->options.threads = std::max(1U, std::thread::hardware_concurrency());
  cmd->add_option("--gt", a->gt, "Annotations JSON")->required();
  cmd->add_option("--traces", a->traces,
                  "Directory of <video stem>.jsonl perception traces (workzone run --save-perception)")
      ->required();
  cmd->add_option("--out", a->out, "Output directory (best_config.yaml, calibration.json, pareto.png)")
      ->required();
  cmd->add_option("--config", a->config, "Starting config YAML (default: built-in defaults)");
  cmd->add_option("--candidates", a->options.random_candidates, "Random candidates")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--refine-rounds", a->options.refine_rounds, "Local refinement rounds")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", a->options.threads, "Worker threads")->check(CLI::PositiveNumber);
  cmd->add_option("--seed", a->options.seed, "Search seed");
  cmd->add_option("--holdout-fraction", a->options.holdout_fraction, "Share of clips held out (by name hash)")
      ->check(CLI::Range(0.0, 0.9));
  cmd->add_option("--max-false-activations-per-hour", a->options.objective.max_false_activations_per_hour,
                  "Constraint (paper: 5)");
  cmd->add_option("--flicker-penalty", a->options.objective.flicker_penalty,
                  "F1 penalty per state change/min above the ground truth's rate");
  cmd->callback([a] {
    const int code = run_calibrate(*a);
    if (code != 0) set_exit_code(code);
  });
}

void add_ablate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "ablate", "The paper's ablation table (detector only, + verification, + hysteresis, + EMA)");
  auto a = std::make_shared<AblateArgs>();
  cmd->add_option("--gt", a->gt, "Annotations JSON")->required();
  cmd->add_option("--traces", a->traces, "Directory of <video stem>.jsonl perception traces")->required();
  cmd->add_option("--out", a->out, "Directory for ablation.md and ablation.json");
  cmd->add_option("--config", a->config, "Config YAML (default: built-in defaults)");
  cmd->callback([a] {
    const int code = run_ablate(*a);
    if (code != 0) set_exit_code(code);
  });
}

}  // namespace workzone::cli
