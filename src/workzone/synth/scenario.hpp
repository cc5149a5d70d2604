#pragma once
// The synthetic drive's world: a straight two-lane one-way road, the ego car in the right lane, and objects
// placed in world coordinates (x = lateral metres from the ego lane centre, + right; z = metres along the
// route). Work zones close the LEFT lane, so channelizing devices sit left of the car and the advance signs
// on the right shoulder, as on a divided highway.
//
// The object model is open on purpose: a new device (e.g. a speed-limit sign) is one ObjectKind value, one
// entry in the kind table (render.cpp) and placements in build_scenario; its trace class is per object.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "workzone/core/result.hpp"

namespace workzone::synth {

enum class ObjectKind {
  // Work-zone devices (appear in the perception trace).
  kCone,
  kDrum,
  kBarricade,
  kVerticalPanel,
  kWarningSign,  // orange diamond, text from SceneObject::text
  kEndSign,      // orange rectangle "END ROAD WORK"
  kArrowBoard,
  kWorkVehicle,
  kWorker,
  // Scenery and traffic (rendered, never in the trace).
  kCar,
  kBuilding,
  kPole,
  kTree,
  // Speed-limit material (appended so existing kinds keep their values). Each is in the trace under the
  // class a detector proposes for it; SceneObject::speed_mph is its value.
  kSpeedLimitSign,  // white R2-1 "SPEED LIMIT NN"; variant bit 1: WORK ZONE plaque above, bit 2: FINES DOUBLE
                    // below
  kAdvisoryPlaque,  // yellow W13-1P "NN MPH" under a yellow warning diamond (the plaque is the labelled box)
  kDigitalSpeedSign,  // white frame, SPEED LIMIT legend, LED dot-matrix digits on black with PWM flicker
  kMessageBoard,      // PCMS trailer: two phases (text / text_b) alternating, LED dots, rolling-shutter bands
};

const char* kind_name(ObjectKind kind);
/// The ROADWork class a detector would report for this kind; empty for scenery.
std::string default_class_name(ObjectKind kind);

/// What the object means for the ground truth (see ground_truth_states in synth.hpp).
enum class ZoneRole { kNone, kAdvanceWarning, kChannelizer, kEndOfZone };

struct SceneObject {
  ObjectKind kind = ObjectKind::kCone;
  double x = 0.0;          // lateral centre, metres, + right of the ego lane centre
  double z = 0.0;          // along the route, metres, at t = 0
  double speed_mps = 0.0;  // moving objects (traffic): z(t) = z + speed_mps * t
  // Extent of the labelled box in the object's plane (metres): [x - width/2, x + width/2] x
  // [elevation, elevation + height] above the road. Signs label the face only, as ROADWork annotates.
  double width = 0.5;
  double height = 1.0;
  double elevation = 0.0;
  double depth = 0.0;         // buildings: extent along z (their side wall is drawn in perspective)
  std::string text;           // signs: lines separated by '\n'
  std::string text_b;         // message boards: the second phase (empty = one phase)
  int speed_mph = 0;          // speed signs: the value shown
  double phase_s = 1.5;       // message boards: seconds per phase
  std::string class_name;     // trace class; empty = not a detector class
  std::uint32_t variant = 0;  // per-object appearance choice (colour, vest, ...) drawn from the seed
  int zone = -1;              // index into Scenario::config.zones, -1 when not part of a zone
  ZoneRole role = ZoneRole::kNone;

  double z_at(double t) const { return z + speed_mps * t; }
};

/// Whether a two-phase message board shows its second phase (text_b) at time t. Boards along a drive are
/// out of step with each other (the offset follows their position).
inline bool board_shows_second_phase(const SceneObject& o, double t) {
  return !o.text_b.empty() && std::fmod(t + o.z * 0.01, 2.0 * o.phase_s) >= o.phase_s;
}

/// One work zone, laid out from `start_m` (the first taper device). Lengths in metres along the route.
struct ZoneSpec {
  double start_m = 420.0;
  // Advance warning signs, spread evenly over this distance before the taper (MUTCD: 100-800 m).
  double warning_span_m = 200.0;
  int warning_signs = 3;
  double taper_m = 50.0;           // merging taper closing the left lane
  double work_m = 150.0;           // activity area with workers and vehicles behind the channelizers
  double termination_m = 30.0;     // taper re-opening the lane
  double end_sign_after_m = 50.0;  // END ROAD WORK sign this far after the last device; <= 0: no sign
  double device_spacing_m = 12.0;  // along the work area; the tapers use half of it
  int workers = 4;
  int vehicles = 2;
  // Portable diamond signs ("WORKERS", "LEFT LANE CLOSED") on stands in the closed lane, this far apart;
  // 0 = none. Activity areas repeat signage like this, and without it the signage cue vanishes inside.
  double in_zone_sign_spacing_m = 60.0;
  bool arrow_board = true;
  bool barricade = true;
};

struct ScenarioConfig {
  std::string name = "default";
  std::uint32_t seed = 1;    // everything random (placements, appearance, noise) derives from it
  double speed_mps = 20.0;   // ego speed, constant (72 km/h)
  double duration_s = 40.0;  // clip length; the route is speed * duration long
  int traffic_cars = 1;      // cars ahead in the ego lane (slightly faster, so they pull away)
  bool scenery = true;       // buildings, poles, trees
  std::vector<ZoneSpec> zones = {ZoneSpec{}};
  // Speed-limit signs (the speed-* presets): which kinds to place inside and ahead of each zone.
  struct SpeedSigns {
    int r2_1 = 0;             // static R2-1 signs
    int advisory = 0;         // W13-1P plaques
    int digital = 0;          // LED speed signs
    int boards = 0;           // two-phase message boards
    double first_m = -120.0;  // first sign relative to the zone start (negative: in the advance area)
    double spacing_m = 150.0;
  } speed;
};

/// A stretch of the route, for documentation and scenario.json.
struct Segment {
  std::string kind;  // plain, advance_warning, taper, work_area, termination, end
  double z_start = 0.0;
  double z_end = 0.0;
  int zone = -1;
};

struct Scenario {
  ScenarioConfig config;
  std::vector<SceneObject> objects;
  std::vector<Segment> segments;
  double route_length_m() const { return config.speed_mps * config.duration_s; }
};

/// Named presets: default (40 s, one zone), short (20 s, compact zone), no-workzone (40 s), two-zones (75 s),
/// and the speed-limit drives at 65 mph: speed-static, speed-digital, speed-board, speed-mixed,
/// speed-degraded (the degradation itself is a RenderConfig choice, see speed_render_preset).
Result<ScenarioConfig> scenario_preset(const std::string& name, std::uint32_t seed);
const std::vector<std::string>& scenario_preset_names();

/// Deterministic for a given config (seed included).
Scenario build_scenario(const ScenarioConfig& config);

nlohmann::json scenario_to_json(const Scenario& scenario);

}  // namespace workzone::synth
