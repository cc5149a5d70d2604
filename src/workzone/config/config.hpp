#pragma once
// The whole configuration. Every default lives in the stage's config struct (next to its tuning advice);
// `workzone config` prints the effective values. A YAML file overrides any subset; unknown keys and
// out-of-range values are load errors naming the key.
#include <set>
#include <string>

#include "workzone/context/scene_context_config.hpp"
#include "workzone/core/result.hpp"
#include "workzone/detect/cue_detector.hpp"
#include "workzone/detect/detector_config.hpp"
#include "workzone/speed/speed_reader_config.hpp"
#include "workzone/temporal/temporal_core.hpp"
#include "workzone/verify/crop_verifier_config.hpp"
#include "workzone/verify/verifier_config.hpp"

namespace workzone {

/// Temporal parameter preset (YAML top-level `preset`). The paper's fusion/state-machine values are
/// calibrated for a trained YOLO; the training-free cue detector's scores have another distribution (it
/// finds channelization reliably and workers or vehicles rarely), so it gets its own preset
/// (kCueTemporalPreset in cue_detector.hpp). "auto" = "cue" when the cue detector runs, else "paper".
inline constexpr const char* kPresetAuto = "auto";
inline constexpr const char* kPresetPaper = "paper";
inline constexpr const char* kPresetCue = "cue";

/// The fusion/state-machine/cue-scoring values of a resolved preset ("paper" = the documented struct
/// defaults, "cue" = kCueTemporalPreset); cue groups are the defaults either way.
TemporalConfig preset_temporal(const std::string& resolved);

struct Config {
  std::string preset = kPresetAuto;  // YAML: preset (auto | paper | cue)
  // Default-constructed = what an empty YAML gives: auto with no detector.model runs the cue detector,
  // so the defaults carry the cue preset (parse_config("") == Config{}).
  TemporalConfig temporal =
      preset_temporal(kPresetCue);   // YAML: fusion.*, state_machine.*, cue_groups.*, cue_scoring.*
  DetectorConfig detector;           // YAML: detector.*
  CueDetectorConfig cue_detector;    // YAML: detector.cue.*
  CropVerifierConfig crop_verifier;  // YAML: crop_verifier.*
  SpeedConfig speed;                 // YAML: speed.* (speed.ocr.*, speed.confirm.*)

  // Image-level model stages, off by default (no weights ship with workzone).
  VerifierConfig verifier;           // YAML: verifier.* (verifier.clip.*)
  SceneContextConfig scene_context;  // YAML: scene_context.* (presets.<context>.*)

  // Not YAML keys; filled by loading and apply_preset().
  std::string resolved_preset = kPresetCue;  // "paper" or "cue"
  // Dotted fusion.* / state_machine.* keys the YAML set explicitly; a preset never overrides them.
  std::set<std::string> explicit_temporal_keys;
};

/// What `preset: auto` becomes. `replaying_perception`: a replayed trace may come from any detector, so
/// auto keeps "paper" there; only an explicit `preset: cue` applies the cue preset to a replay.
std::string resolve_preset(const Config& config, bool replaying_perception = false);
/// Sets every fusion.* / state_machine.* field not in `explicit_temporal_keys` to the resolved preset's
/// value and records the result in `resolved_preset`. parse_config calls it with replaying = false; a
/// replay of perception should call it again with true.
void apply_preset(Config& config, bool replaying_perception = false);

/// Loads and validates a YAML file on top of the defaults.
Result<Config> load_config(const std::string& path);
/// Same, from text; `source_name` is used in error messages.
Result<Config> parse_config(const std::string& yaml_text, const std::string& source_name);
/// The configuration as YAML (for `workzone config` and for saving next to run outputs).
std::string config_to_yaml(const Config& config);
/// Every key of `config` with its type, value, range and one-line description.
ConfigReference describe_config(const Config& config);
/// docs/config.md: every key with its default (and the paper preset's where it differs), range and
/// description, as Markdown (`workzone config --reference-markdown`).
std::string config_reference_markdown();

}  // namespace workzone
