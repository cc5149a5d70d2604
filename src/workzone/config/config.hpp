#pragma once
// The whole configuration. Every default lives in the stage's config struct (next to its tuning advice);
// `workzone config` prints the effective values. A YAML file overrides any subset; unknown keys and
// out-of-range values are load errors naming the key.
#include <string>

#include "workzone/core/result.hpp"
#include "workzone/detect/detector_config.hpp"
#include "workzone/temporal/temporal_core.hpp"

namespace workzone {

struct Config {
  TemporalConfig temporal;  // YAML: fusion.*, state_machine.*, cue_groups.*
  DetectorConfig detector;  // YAML: detector.*
};

/// Loads and validates a YAML file on top of the defaults.
Result<Config> load_config(const std::string& path);
/// Same, from text; `source_name` is used in error messages.
Result<Config> parse_config(const std::string& yaml_text, const std::string& source_name);
/// The configuration as YAML (for `workzone config` and for saving next to run outputs).
std::string config_to_yaml(const Config& config);

}  // namespace workzone
