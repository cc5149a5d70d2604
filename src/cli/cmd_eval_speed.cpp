// `workzone eval-speed`: scores a run's speed-limit reading against a synthetic drive's speed_truth.json.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "workzone/speed/speed_eval.hpp"

namespace workzone::cli {

void add_eval_speed_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval-speed", "Score speed-limit reading against speed_truth.json");
  struct Options {
    std::string truth, run, out;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--truth", o->truth, "speed_truth.json written by workzone synth")->required();
  cmd->add_option("--run", o->run, "Run directory (events.jsonl) of workzone run")->required();
  cmd->add_option("--out", o->out, "Output directory for speed_metrics.json and speed_metrics.md")
      ->required();
  cmd->callback([o] {
    auto result = evaluate_speed_files(o->truth, o->run);
    if (!result) {
      std::cerr << "workzone: " << result.error().message << "\n";
      set_exit_code(2);
      return;
    }
    std::error_code ec;
    std::filesystem::create_directories(o->out, ec);
    const std::filesystem::path out(o->out);
    std::ofstream(out / "speed_metrics.json") << result->dump(2) << "\n";
    const std::string md = speed_eval_markdown(*result);
    std::ofstream(out / "speed_metrics.md") << md;
    if (!std::filesystem::is_regular_file(out / "speed_metrics.md")) {
      std::cerr << "workzone: " << o->out << ": cannot write metrics\n";
      set_exit_code(2);
      return;
    }
    std::cout << md;
  });
}

}  // namespace workzone::cli
