#include <iostream>

#include "cli/commands.hpp"
#include "workzone/config/config.hpp"

namespace workzone::cli {
namespace {
int g_exit_code = 0;  // the one process-wide value CLI11 callbacks need to report back to main()
}

void set_exit_code(int code) { g_exit_code = code; }
int exit_code() { return g_exit_code; }

void add_config_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("config", "Validate a config file and print the effective configuration");
  auto path = std::make_shared<std::string>();
  auto reference = std::make_shared<bool>(false);
  auto* file = cmd->add_option("file", *path, "YAML config (omit to print the documented defaults)");
  cmd->add_flag("--reference-markdown", *reference,
                "Print every key with its default, range and description as Markdown (docs/config.md)")
      ->excludes(file);
  cmd->callback([path, reference] {
    if (*reference) {
      std::cout << config_reference_markdown();
      return;
    }
    Result<Config> config = path->empty() ? Result<Config>(Config{}) : load_config(*path);
    if (!config) {
      std::cerr << "workzone: " << config.error().message << "\n";
      set_exit_code(2);
      return;
    }
    std::cout << config_to_yaml(*config);
  });
}

}  // namespace workzone::cli
