// `workzone report`: one self-contained HTML page from a run/eval directory.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "workzone/eval/html_report.hpp"

namespace workzone::cli {

void add_report_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("report", "Gather eval/calibrate/ablate outputs into one self-contained HTML page");
  auto dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("run_dir", *dir,
                  "Directory written by workzone eval (metrics.json, plots/), calibrate or ablate")
      ->required();
  cmd->add_option("--out", *out, "HTML file (default RUN_DIR/report.html)");
  cmd->callback([dir, out] {
    auto html = eval::build_html_report(*dir);
    if (!html) {
      std::cerr << "workzone: " << html.error().message << "\n";
      set_exit_code(2);
      return;
    }
    const std::string path = out->empty() ? (std::filesystem::path(*dir) / "report.html").string() : *out;
    std::ofstream f(path, std::ios::binary);
    f << *html;
    if (!f) {
      std::cerr << "workzone: " << path << ": cannot write\n";
      set_exit_code(2);
      return;
    }
    std::cout << "wrote " << path << " (" << html->size() / 1024 << " KiB)\n";
  });
}

}  // namespace workzone::cli
