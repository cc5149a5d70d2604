#pragma once
// Runs an external program (sbatch, squeue, a workzone subcommand) with its arguments passed as they are,
// no shell in between, and collects what it prints.
#include <string>
#include <vector>

#include "workzone/core/result.hpp"

namespace workzone::fleet {

struct ProcessOutput {
  int exit_code = -1;  // 128 + signal when the program was killed
  std::string out;     // stdout
  std::string err;     // stderr
};

/// Runs argv[0] (looked up in PATH) and waits for it; an error only when it cannot be started.
Result<ProcessOutput> run_process(const std::vector<std::string>& argv);

/// Whether `program` is an executable found in PATH (or a path to one).
bool program_available(const std::string& program);

}  // namespace workzone::fleet
