#include "workzone/context/scene_context_config.hpp"

namespace workzone {
namespace {

// Sets the fields named in `values` (by their YAML key) on a FusionConfig / StateMachineConfig.
struct FieldSetter {
  const std::map<std::string, double>& values;
  void number(const char* key, double& value, double, double, const char* = "") {
    if (auto it = values.find(key); it != values.end()) value = it->second;
  }
};

}  // namespace

TemporalConfig apply_overrides(const TemporalConfig& base, const ParameterOverrides& overrides) {
  TemporalConfig t = base;
  FieldSetter fusion{overrides.fusion};
  visit_fields(fusion, t.fusion);
  FieldSetter machine{overrides.state_machine};
  visit_fields(machine, t.state_machine);
  return t;
}

Status validate(const SceneContextConfig& config, const TemporalConfig& base) {
  if (config.enabled && config.model.empty())
    return fail("scene_context.enabled is true but scene_context.model is not set");
  if (config.enabled && config.names.empty())
    return fail("scene_context.enabled is true but scene_context.names is not set");
  for (const auto& [label, overrides] : config.presets) {
    const StateMachineConfig sm = apply_overrides(base, overrides).state_machine;
    const std::string where = "scene_context.presets." + label + ": state_machine.";
    if (sm.entry_threshold < sm.approach_threshold)
      return fail(where + "entry_threshold (" + std::to_string(sm.entry_threshold) +
                  ") must not be below approach_threshold (" + std::to_string(sm.approach_threshold) + ")");
    if (sm.exit_threshold > sm.entry_threshold)
      return fail(where + "exit_threshold (" + std::to_string(sm.exit_threshold) +
                  ") must not be above entry_threshold (" + std::to_string(sm.entry_threshold) + ")");
  }
  return {};
}

}  // namespace workzone
