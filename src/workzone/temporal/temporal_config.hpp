#pragma once
// Defaults are the paper's ("Visual Perception for Work Zone Detection"), calibrated there by a constrained
// grid search (max event F1 with <= 5 false activations per hour) on 406 ROADWork videos.
#include <string>
#include <vector>

#include "workzone/config/fields.hpp"

namespace workzone {

struct FusionConfig {
  // Verification runs, and is fused, only when c_yolo exceeds this gate. Lower it to let the verifier
  // veto weaker detector evidence (more verifier calls); raise it to trust the detector alone more often.
  double clip_gate = 0.45;
  // Weight of c_yolo in the fused score above the gate; 1 - yolo_weight goes to the verifier score.
  double yolo_weight = 0.6;
  // EMA smoothing per processed frame: higher reacts faster but flickers more. At 30 fps, 0.3 gives a
  // time constant of about 3 frames (0.1 s); at stride k the same beta spans k times the time.
  double ema_beta = 0.3;
};

struct StateMachineConfig {
  double approach_threshold = 0.30;  // OUTSIDE -> APPROACHING when c_ema reaches it
  double entry_threshold = 0.70;     // -> INSIDE; the gap to exit_threshold is the hysteresis
  double exit_threshold = 0.45;      // INSIDE -> EXITING below it
  // Evidence must stay below approach_threshold this long (seconds of frame time) to return to OUTSIDE.
  double outside_confirm_s = 0.67;
  // An APPROACHING that never reaches INSIDE gives up after this long; re-entry waits for evidence to drop.
  double approach_timeout_s = 30.0;
};

/// Cue groups: c_yolo is the mean over groups of the best detection score in each group. A class name
/// ending in '*' matches every class with that prefix.
struct CueGroupsConfig {
  NamedLists groups = {
      {"channelization",
       {"Cone", "Fence", "Drum", "Barricade", "Barrier", "Vertical Panel", "Tubular Marker"}},
      {"signage",
       {"Arrow Board", "Temporary Traffic Control Message Board", "Temporary Traffic Control Sign",
        "Temporary Traffic Control Sign: *"}},
      {"equipment", {"Police Vehicle", "Work Vehicle", "Work Equipment"}},
      {"personnel", {"Police Officer", "Worker"}},
  };
};

/// How the per-group maxima combine into c_yolo. The paper: every group weighs the same and only the best
/// detection of a group counts (empty weights, crowd_gain 0). A detector whose groups differ in
/// reliability (the training-free cue detector finds channelization far more reliably than workers or
/// vehicles) is better served by unequal weights and by counting how many devices line the road.
struct CueScoringConfig {
  // Weight per cue group name (a group not listed weighs 1). c_yolo = sum_g w_g * term_g / sum_g w_g,
  // so weights are relative. Raise a group's weight when its detections are reliable evidence on their own.
  NamedNumbers group_weights;
  // term_g = min(1, max_g + crowd_gain * (sum of the group's other detection scores)). 0 = the paper's
  // max only. 0.25 lets four extra clear cones add one full unit: a lined lane saturates the group even
  // when no single device is close, while one stray cone stays at its own score.
  double crowd_gain = 0.0;
};

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, CueScoringConfig> {
  v.named_numbers("group_weights", c.group_weights, 0.0, 100.0,
                  "Weight of each cue group in c_yolo (a group not listed weighs 1); weights are relative");
  v.number("crowd_gain", c.crowd_gain, 0.0, 1.0,
           "What a group's other detections add to its best score: term = min(1, best + gain x their sum); 0 "
           "= best only (the paper)");
}

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, FusionConfig> {
  v.number("clip_gate", c.clip_gate, 0.0, 1.0,
           "The verifier runs, and its score is fused, only when c_yolo exceeds this");
  v.number("yolo_weight", c.yolo_weight, 0.0, 1.0,
           "Weight of c_yolo in the fused score above the gate; the verifier's score gets the rest");
  v.number(
      "ema_beta", c.ema_beta, 1e-6, 1.0,
      "EMA weight of the newest fused score per processed frame: higher reacts faster and flickers more");
}

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, StateMachineConfig> {
  v.number("approach_threshold", c.approach_threshold, 0.0, 1.0,
           "OUTSIDE -> APPROACHING when c_ema reaches this");
  v.number("entry_threshold", c.entry_threshold, 0.0, 1.0, "-> INSIDE when c_ema reaches this");
  v.number("exit_threshold", c.exit_threshold, 0.0, 1.0,
           "INSIDE -> EXITING when c_ema falls below this (the gap to entry_threshold is the hysteresis)");
  v.number("outside_confirm_s", c.outside_confirm_s, 0.0, 3600.0,
           "Seconds c_ema must stay below approach_threshold before the state returns to OUTSIDE");
  v.number(
      "approach_timeout_s", c.approach_timeout_s, 0.0, 86400.0,
      "Seconds an APPROACHING that never reaches INSIDE lasts; re-entry then waits for the evidence to drop");
}

}  // namespace workzone
