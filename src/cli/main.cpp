// The workzone command line: parses arguments and wires library stages; no logic of its own.
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"workzone: road work zone state and law-aware temporary speed limits from a forward camera"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "workzone 0.1.0");
  workzone::cli::add_run_command(app);
  workzone::cli::add_config_command(app);
  workzone::cli::add_eval_command(app);
  workzone::cli::add_report_command(app);
  workzone::cli::add_calibrate_command(app);
  workzone::cli::add_ablate_command(app);
  workzone::cli::add_synth_command(app);
  workzone::cli::add_signs_command(app);
  workzone::cli::add_eval_speed_command(app);
  workzone::cli::add_fleet_command(app);
  CLI11_PARSE(app, argc, argv);
  return workzone::cli::exit_code();
}
