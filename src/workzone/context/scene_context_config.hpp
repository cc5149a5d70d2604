#pragma once
// Scene context (highway / urban / suburban): an image classifier whose smoothed label selects a preset of
// temporal parameters. Off by default: no classifier weights ship with workzone.
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <type_traits>

#include "workzone/core/result.hpp"
#include "workzone/temporal/temporal_core.hpp"

namespace workzone {

/// The contexts a preset can be given for, and the labels a names file may use.
inline constexpr std::array<const char*, 3> kSceneContexts = {"highway", "urban", "suburban"};

/// The fusion.* / state_machine.* keys a context preset sets; every other key keeps the base value.
struct ParameterOverrides {
  std::map<std::string, double> fusion;         // e.g. {"clip_gate": 0.4}
  std::map<std::string, double> state_machine;  // e.g. {"entry_threshold": 0.6}
  bool empty() const { return fusion.empty() && state_machine.empty(); }
};

struct SceneContextConfig {
  bool enabled = false;
  // Classifier ONNX (ResNet-18 style): input [1, 3, 224, 224] float32 (ImageNet mean/std), output [1, N]
  // logits. The reference's scene_context_classifier.pt (torchvision ResNet18, fc -> 3) exports to this.
  std::string model;
  // Label order of the N logits: one label per line, or a YAML list / `names:` mapping. Labels must be
  // highway, urban or suburban. The reference's inference order is highway, urban, suburban; a model
  // trained with torchvision's ImageFolder has the alphabetical order highway, suburban, urban.
  std::string names;
  // Classify every k-th processed frame (the reference Jetson app: 15, i.e. 2 Hz at 30 fps). Scene type
  // changes over tens of seconds, so larger values cost nothing but latency.
  int every_n_frames = 15;
  // Majority vote over the last N classifications; a tie keeps the current label. With every_n_frames 15
  // at 30 fps, 5 votes span 2.5 s: a context switch takes effect after about 3 agreeing votes (1.5 s).
  int vote_window = 5;
  // "center_crop": short side to 224, centre crop (torchvision's evaluation transform). "squash": the whole
  // frame resized to 224 x 224, which is what the reference's classifier was trained and run with.
  std::string resize = "center_crop";
  int threads = 1;  // ONNX Runtime intra-op threads
  // Per context, the fusion.* / state_machine.* keys to use while that context holds (same names and
  // ranges as the top-level sections); keys not named keep the configured value. For example
  //   presets: {highway: {state_machine: {entry_threshold: 0.5, exit_threshold: 0.3}},
  //             urban: {fusion: {clip_gate: 0.5}}}
  // The reference's Jetson presets (for its own score formula, not directly transferable) lower
  // entry/exit to 0.50/0.30 on highways and suburbs and keep 0.60/0.40 in cities.
  std::map<std::string, ParameterOverrides> presets;
};

namespace detail {

// Visits the numeric fields of FusionConfig / StateMachineConfig as optional overrides: reading records only
// the keys present (with the fields' own range checks, unknown keys are errors); writing emits only those.
template <typename V, typename M>
struct OverrideFields {
  V& v;
  M& values;
  template <typename D>
  void number(const char* key, D&, double lo, double hi, const char* doc = "") {
    if constexpr (std::is_same_v<V, ConfigWriter>) {
      if (auto it = values.find(key); it != values.end()) v.number(key, it->second, lo, hi, doc);
    } else {
      double x = std::numeric_limits<double>::quiet_NaN();  // unset: the reference shows no default
      v.number(key, x, lo, hi, doc);
      if (!std::isnan(x)) values[key] = x;
    }
  }
};

template <typename Config, typename V, typename M>
void visit_overrides(V& v, M& values) {
  OverrideFields<V, M> o{v, values};
  Config defaults;
  visit_fields(o, defaults);
}

}  // namespace detail

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, SceneContextConfig> {
  constexpr bool kWriting = std::is_same_v<V, ConfigWriter>;
  v.flag("enabled", c.enabled, "Run the scene classifier (no classifier weights ship with workzone)");
  v.text("model", c.model,
         "Classifier ONNX: [1, 3, 224, 224] float32 (ImageNet mean/std) in, [1, N] logits out");
  v.text("names", c.names,
         "Label order of the N logits: one per line or a YAML list; labels are highway, urban, suburban");
  v.integer("every_n_frames", c.every_n_frames, 1, 100000, "Classify every n-th processed frame");
  v.integer("vote_window", c.vote_window, 1, 1000,
            "Majority vote over the last n classifications; a tie keeps the current label");
  v.choice("resize", c.resize, {"center_crop", "squash"},
           "center_crop (short side to 224, centre crop) or squash (the whole frame to 224 x 224)");
  v.integer("threads", c.threads, 1, 64, "ONNX Runtime intra-op threads");
  if constexpr (kDocumentingVisitor<V>) {
    // One description for the three contexts' keys.
    v.section(
        "presets",
        [&](auto& ps) {
          ps.section(
              "<context>",
              [&](auto& s) {
                ParameterOverrides p;
                s.section(
                    "fusion", [&](auto& f) { detail::visit_overrides<FusionConfig>(f, p.fusion); },
                    "Any fusion.* key, used while the context holds");
                s.section(
                    "state_machine",
                    [&](auto& f) { detail::visit_overrides<StateMachineConfig>(f, p.state_machine); },
                    "Any state_machine.* key, used while the context holds");
              },
              "highway, urban or suburban");
        },
        "Per scene context, the fusion.* / state_machine.* values used while it holds; unset keys keep the "
        "configured value");
    return;
  }
  bool any = false;
  for (const auto& [label, p] : c.presets) any = any || !p.empty();
  if (kWriting && !any) return;
  v.section("presets", [&](auto& ps) {
    for (const char* label : kSceneContexts) {
      if constexpr (kWriting) {
        auto it = c.presets.find(label);
        if (it == c.presets.end() || it->second.empty()) continue;
        ps.section(label, [&](auto& s) {
          if (!it->second.fusion.empty())
            s.section("fusion",
                      [&](auto& f) { detail::visit_overrides<FusionConfig>(f, it->second.fusion); });
          if (!it->second.state_machine.empty())
            s.section("state_machine", [&](auto& f) {
              detail::visit_overrides<StateMachineConfig>(f, it->second.state_machine);
            });
        });
      } else {
        ps.section(label, [&](auto& s) {
          ParameterOverrides& p = c.presets[label];
          s.section("fusion", [&](auto& f) { detail::visit_overrides<FusionConfig>(f, p.fusion); });
          s.section("state_machine",
                    [&](auto& f) { detail::visit_overrides<StateMachineConfig>(f, p.state_machine); });
          if (p.empty()) c.presets.erase(label);
        });
      }
    }
  });
}

/// `base` with the overrides applied.
TemporalConfig apply_overrides(const TemporalConfig& base, const ParameterOverrides& overrides);

/// Load-time checks the field ranges cannot express: a model and names file when enabled, and every preset
/// applied to `base` keeps approach <= entry and exit <= entry.
Status validate(const SceneContextConfig& config, const TemporalConfig& base);

}  // namespace workzone
