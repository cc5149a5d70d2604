// `workzone eval`: scores predicted timelines against annotations with the reference harness's metrics.
#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "workzone/eval/dataset.hpp"
#include "workzone/eval/metrics.hpp"
#include "workzone/eval/plots.hpp"
#include "workzone/eval/report.hpp"

namespace workzone::cli {

namespace {
struct EvalArgs {
  std::string gt;
  std::string pred;
  std::string out;
  eval::EvalOptions options;
  bool reference_file_selection = false;
  double fallback_fps = 0.0;
  bool plots = true;
};

int run_eval(const EvalArgs& a) {
  auto gt = eval::read_ground_truth(a.gt);
  if (!gt) {
    std::cerr << "workzone: " << gt.error().message << "\n";
    return 2;
  }
  eval::PredictionReadOptions read_options;
  read_options.reference_file_selection = a.reference_file_selection;
  auto preds = eval::read_predictions(a.pred, read_options);
  if (!preds) {
    std::cerr << "workzone: " << preds.error().message << "\n";
    return 2;
  }
  if (a.fallback_fps > 0) {
    for (auto& [video, p] : *preds) {
      if (!p.fps) p.fps = a.fallback_fps;
    }
  }
  const eval::EvalReport report = eval::evaluate(*gt, *preds, a.options);
  if (auto st = eval::write_report(report, a.options, a.out); !st) {
    std::cerr << "workzone: " << st.error().message << "\n";
    return 2;
  }
  if (a.plots) {
    if (auto st = eval::write_eval_plots(report, *gt, *preds, a.out); !st) {
      std::cerr << "workzone: " << st.error().message << "\n";
      return 2;
    }
  }
  const auto& s = report.summary;
  auto show = [&](const char* name) {
    const auto it = s.find(std::string(name) + "_mean");
    std::cout << "  " << name << ": ";
    if (it == s.end() || !it->second) {
      std::cout << "n/a\n";
    } else {
      std::cout << *it->second << "\n";
    }
  };
  std::cout << "evaluated " << *s.at("videos_evaluated") << " of " << *s.at("videos_total") << " videos -> "
            << a.out << "/metrics.json\n";
  for (const char* m : {"frame_accuracy", "event_precision", "event_recall", "event_overlap_precision",
                        "event_overlap_recall", "transition_precision", "transition_recall", "macro_f1",
                        "false_activations_per_hour", "flicker_per_min"}) {
    show(m);
  }
  return 0;
}
}  // namespace

void add_eval_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "Score predicted timelines against work-zone annotations");
  auto args = std::make_shared<EvalArgs>();
  cmd->add_option("--gt", args->gt, "Annotations JSON ({video: {state: [[start, end], ...]}})")->required();
  cmd->add_option(
         "--pred", args->pred,
         "timeline.csv, a directory of <stem>_timeline.csv or <stem>/timeline.csv, or predictions JSON")
      ->required();
  cmd->add_option("--out", args->out, "Output directory (metrics.json, metrics.md, plots/)")->required();
  cmd->add_option("--transition-tolerance-frames", args->options.transition_tolerance_frames,
                  "Transition match tolerance in frames (reference default 0)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--min-event-overlap-frames", args->options.min_event_overlap_frames,
                  "Minimum inclusive overlap for an event match (default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--reference-file-selection", args->reference_file_selection,
                "Reproduce the reference's directory scan (sota_*.csv ignored next to *_timeline*.csv)");
  cmd->add_option("--fps", args->fallback_fps,
                  "fps for timelines without time_sec (the reference leaves their *_sec metrics null)");
  cmd->add_flag("!--no-plots", args->plots, "Skip the PNG plots");
  cmd->callback([args] {
    const int code = run_eval(*args);
    if (code != 0) set_exit_code(code);
  });
}

}  // namespace workzone::cli
