#pragma once
#include <CLI/CLI.hpp>

namespace workzone::cli {

// Each subcommand lives in its own cmd_<name>.cpp and records its exit code here.
void add_config_command(CLI::App& app);
void add_eval_command(CLI::App&);
void add_report_command(CLI::App&);
void add_calibrate_command(CLI::App&);
void add_ablate_command(CLI::App&);
void add_run_command(CLI::App& app);
void add_synth_command(CLI::App&);
void add_signs_command(CLI::App&);
void add_eval_speed_command(CLI::App&);
void add_fleet_command(CLI::App&);

void set_exit_code(int code);
int exit_code();

}  // namespace workzone::cli
