#include "workzone/synth/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "workzone/synth/random.hpp"

namespace workzone::synth {
namespace {

// Lateral geometry shared with the renderer (render.cpp draws the same lines).
constexpr double kTaperOuterX = -5.2;  // left edge of the closed left lane
constexpr double kChannelX = -2.0;     // just left of the dashed lane line at x = -1.8
constexpr double kRightSignX = 4.6;    // right shoulder, beyond the edge line at 1.8 and 2.5 m shoulder
constexpr double kLeftSignX = -7.4;    // median, beyond the left edge line at -5.4
constexpr double kClosedLaneX = -3.6;  // centre of the closed lane

SceneObject make_object(ObjectKind kind, double x, double z) {
  SceneObject o;
  o.kind = kind;
  o.x = x;
  o.z = z;
  o.class_name = default_class_name(kind);
  // Sizes follow MUTCD Part 6 minimums (28" cones, 36" drums, 48" diamond signs, Type III barricades).
  switch (kind) {
    case ObjectKind::kCone:
      o.width = 0.36, o.height = 0.71;
      break;
    case ObjectKind::kDrum:
      o.width = 0.60, o.height = 0.95;
      break;
    case ObjectKind::kBarricade:
      o.width = 2.4, o.height = 1.5;
      break;
    case ObjectKind::kVerticalPanel:
      o.width = 0.30, o.height = 1.15;
      break;
    case ObjectKind::kWarningSign:
      o.width = 1.72, o.height = 1.72, o.elevation = 1.5;
      break;
    case ObjectKind::kEndSign:
      o.width = 1.5, o.height = 0.75, o.elevation = 1.8;
      o.text = "END\nROAD WORK";
      break;
    case ObjectKind::kArrowBoard:
      o.width = 2.4, o.height = 1.2, o.elevation = 1.9;
      break;
    case ObjectKind::kWorkVehicle:
      o.width = 2.3, o.height = 2.7;
      break;
    case ObjectKind::kWorker:
      o.width = 0.6, o.height = 1.8;
      break;
    case ObjectKind::kCar:
      o.width = 1.8, o.height = 1.45;
      break;
    case ObjectKind::kBuilding:
      o.width = 12.0, o.height = 8.0, o.depth = 15.0;
      break;
    case ObjectKind::kPole:
      o.width = 0.3, o.height = 9.0;
      break;
    case ObjectKind::kTree:
      o.width = 4.0, o.height = 7.0;
      break;
    // Expressway work-zone sizes (MUTCD Table 6F-1): R2-1 36" x 48", W13-1P 36" x 36" (freeway) under a 48" diamond,
    // a trailer-mounted digital sign, and a full-size PCMS with 18" characters.
    case ObjectKind::kSpeedLimitSign:
      o.width = 0.91, o.height = 1.22, o.elevation = 1.8;
      break;
    case ObjectKind::kAdvisoryPlaque:
      o.width = 0.91, o.height = 0.91, o.elevation = 1.4;
      break;
    case ObjectKind::kDigitalSpeedSign:
      o.width = 1.0, o.height = 1.5, o.elevation = 1.4;
      break;
    case ObjectKind::kMessageBoard:
      o.width = 3.3, o.height = 1.6, o.elevation = 2.0;
      break;
  }
  return o;
}

void add_line_of_devices(std::vector<SceneObject>& out, Random& rng, ObjectKind kind, double x0, double z0,
                         double x1, double z1, double spacing, int zone) {
  const int n = std::max(1, static_cast<int>(std::ceil((z1 - z0) / spacing)));
  for (int i = 0; i <= n; ++i) {
    const double f = static_cast<double>(i) / n;
    SceneObject o = make_object(kind, x0 + (x1 - x0) * f + rng.uniform(-0.08, 0.08),
                                z0 + (z1 - z0) * f + (i == 0 || i == n ? 0.0 : rng.uniform(-0.4, 0.4)));
    o.zone = zone;
    o.role = ZoneRole::kChannelizer;
    o.variant = rng.bits();
    out.push_back(o);
  }
}

void add_zone(Scenario& s, Random& rng, const ZoneSpec& spec, int zone) {
  static constexpr const char* kWarningTexts[] = {"ROAD WORK\nAHEAD", "LEFT LANE\nCLOSED\nAHEAD",
                                                  "MERGE\nRIGHT", "ROAD WORK\n500 FT"};
  auto& objs = s.objects;
  const double z0 = spec.start_m;
  const double taper_end = z0 + spec.taper_m;
  const double work_end = taper_end + spec.work_m;
  const double term_end = work_end + spec.termination_m;
  const double first_sign = z0 - spec.warning_span_m;

  if (spec.warning_signs > 0) s.segments.push_back({"advance_warning", first_sign, z0, zone});
  s.segments.push_back({"taper", z0, taper_end, zone});
  s.segments.push_back({"work_area", taper_end, work_end, zone});
  s.segments.push_back({"termination", work_end, term_end, zone});

  for (int i = 0; i < spec.warning_signs; ++i) {
    const double z = first_sign + spec.warning_span_m * i / spec.warning_signs;
    SceneObject sign = make_object(ObjectKind::kWarningSign, kRightSignX + rng.uniform(-0.2, 0.2), z);
    sign.text = kWarningTexts[i % 4];
    sign.zone = zone;
    sign.role = ZoneRole::kAdvanceWarning;
    objs.push_back(sign);
    // Divided highways repeat the first sign on the median side.
    if (i == 0) {
      sign.x = kLeftSignX;
      objs.push_back(sign);
    }
  }

  const ObjectKind taper_kind = rng.bernoulli(0.5) ? ObjectKind::kCone : ObjectKind::kDrum;
  const double r = rng.uniform();
  const ObjectKind line_kind =
      r < 0.4 ? taper_kind : (r < 0.7 ? ObjectKind::kVerticalPanel : ObjectKind::kCone);
  const double half = spec.device_spacing_m / 2.0;
  add_line_of_devices(objs, rng, taper_kind, kTaperOuterX, z0, kChannelX, taper_end, half, zone);
  add_line_of_devices(objs, rng, line_kind, kChannelX, taper_end + spec.device_spacing_m, kChannelX, work_end,
                      spec.device_spacing_m, zone);
  add_line_of_devices(objs, rng, taper_kind, kChannelX, work_end + half, kTaperOuterX, term_end, half, zone);

  if (spec.arrow_board) {
    SceneObject a = make_object(ObjectKind::kArrowBoard, -4.5, z0 + spec.taper_m * 0.6);
    a.zone = zone;
    objs.push_back(a);
  }
  if (spec.barricade) {
    SceneObject b = make_object(ObjectKind::kBarricade, kClosedLaneX - 0.2, taper_end + 6.0);
    b.zone = zone;
    objs.push_back(b);
  }
  const double lo = taper_end + std::min(20.0, spec.work_m * 0.2);
  const double hi = work_end - std::min(10.0, spec.work_m * 0.1);
  for (int i = 0; i < spec.vehicles; ++i) {
    const double z = lo + (hi - lo) * (i + 0.5) / spec.vehicles + rng.uniform(-5.0, 5.0);
    SceneObject v = make_object(ObjectKind::kWorkVehicle, kClosedLaneX - 0.1, z);
    v.zone = zone;
    v.variant = rng.bits();
    objs.push_back(v);
  }
  for (int i = 0; i < spec.workers; ++i) {
    SceneObject w = make_object(ObjectKind::kWorker, rng.uniform(-4.6, -2.9), rng.uniform(lo, hi));
    w.zone = zone;
    w.variant = rng.bits();
    objs.push_back(w);
  }
  if (spec.in_zone_sign_spacing_m > 0.0) {
    static constexpr const char* kInZoneTexts[] = {"WORKERS", "LEFT LANE\nCLOSED"};
    int i = 0;
    for (double z = taper_end + spec.in_zone_sign_spacing_m * 0.5; z < work_end;
         z += spec.in_zone_sign_spacing_m) {
      SceneObject sign = make_object(ObjectKind::kWarningSign, -4.6, z + rng.uniform(-3.0, 3.0));
      sign.width = sign.height = 1.22;  // 36" sign on a portable stand
      sign.elevation = 0.35;
      sign.text = kInZoneTexts[i++ % 2];
      sign.zone = zone;
      objs.push_back(sign);
    }
  }
  if (spec.end_sign_after_m > 0.0) {
    SceneObject e = make_object(ObjectKind::kEndSign, kRightSignX, term_end + spec.end_sign_after_m);
    e.zone = zone;
    e.role = ZoneRole::kEndOfZone;
    objs.push_back(e);
    s.segments.push_back({"end", term_end, e.z, zone});
  }
}

/// Speed signs of one zone, on the right shoulder, in a seeded order with seeded values. Their values
/// change from sign to sign so that every sign's reading is distinguishable in the evaluation.
void add_speed_signs(Scenario& s, Random& rng, const ScenarioConfig::SpeedSigns& sp, const ZoneSpec& spec,
                     int zone) {
  std::vector<ObjectKind> kinds;
  for (int i = 0; i < sp.r2_1; ++i) kinds.push_back(ObjectKind::kSpeedLimitSign);
  for (int i = 0; i < sp.digital; ++i) kinds.push_back(ObjectKind::kDigitalSpeedSign);
  for (int i = 0; i < sp.boards; ++i) kinds.push_back(ObjectKind::kMessageBoard);
  for (int i = 0; i < sp.advisory; ++i) kinds.push_back(ObjectKind::kAdvisoryPlaque);
  for (std::size_t i = kinds.size(); i > 1; --i)
    std::swap(kinds[i - 1], kinds[static_cast<std::size_t>(rng.integer(0, static_cast<int>(i) - 1))]);
  int previous = 0;
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    double z = spec.start_m + sp.first_m + sp.spacing_m * static_cast<double>(i);
    // Keep clear of the advance warning signs on the same shoulder (one sign must not hide another).
    for (const SceneObject& o : s.objects)
      if (o.x > 3.0 && std::abs(o.z - z) < 20.0) z = o.z + 25.0;
    const double x =
        kinds[i] == ObjectKind::kMessageBoard ? kRightSignX + 1.4 : kRightSignX + rng.uniform(-0.2, 0.2);
    SceneObject o = make_object(kinds[i], x, z);
    int v = previous;
    while (v == previous) v = 5 * rng.integer(5, 14);  // 25..70 mph
    previous = v;
    o.speed_mph = v;
    o.zone = zone;
    o.variant = rng.bits();
    const std::string mph = std::to_string(v);
    switch (kinds[i]) {
      case ObjectKind::kSpeedLimitSign:
        o.text = "SPEED\nLIMIT\n" + mph;
        if (o.variant & 2U) o.elevation += 0.55;  // room for the FINES DOUBLE plaque below
        break;
      case ObjectKind::kAdvisoryPlaque:
        o.text = mph + "\nMPH";
        break;
      case ObjectKind::kDigitalSpeedSign:
        o.text = mph;
        break;
      case ObjectKind::kMessageBoard:
        o.text = "SPEED\nLIMIT";
        o.text_b = mph + "\nMPH";
        o.phase_s = 1.5;
        break;
      default:
        break;
    }
    s.objects.push_back(o);
  }
}

void add_scenery(Scenario& s, Random& rng, double length) {
  for (double z = rng.uniform(10.0, 40.0); z < length; z += 50.0) {
    s.objects.push_back(make_object(ObjectKind::kPole, 8.0, z));
  }
  for (int side = -1; side <= 1; side += 2) {
    for (double z = rng.uniform(0.0, 20.0); z < length; z += rng.uniform(12.0, 45.0)) {
      SceneObject t =
          make_object(ObjectKind::kTree, side * rng.uniform(11.0, 20.0) - (side < 0 ? 2.0 : 0.0), z);
      t.height = rng.uniform(5.0, 10.0);
      t.width = t.height * rng.uniform(0.45, 0.7);
      t.variant = rng.bits();
      s.objects.push_back(t);
    }
    for (double z = rng.uniform(20.0, 80.0); z < length; z += rng.uniform(40.0, 130.0)) {
      SceneObject b = make_object(ObjectKind::kBuilding, side * rng.uniform(26.0, 40.0), z);
      b.width = rng.uniform(8.0, 20.0);
      b.height = rng.uniform(5.0, 15.0);
      b.depth = rng.uniform(10.0, 25.0);
      b.variant = rng.bits();
      s.objects.push_back(b);
    }
  }
}

}  // namespace

const char* kind_name(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kCone:
      return "cone";
    case ObjectKind::kDrum:
      return "drum";
    case ObjectKind::kBarricade:
      return "barricade";
    case ObjectKind::kVerticalPanel:
      return "vertical_panel";
    case ObjectKind::kWarningSign:
      return "warning_sign";
    case ObjectKind::kEndSign:
      return "end_sign";
    case ObjectKind::kArrowBoard:
      return "arrow_board";
    case ObjectKind::kWorkVehicle:
      return "work_vehicle";
    case ObjectKind::kWorker:
      return "worker";
    case ObjectKind::kCar:
      return "car";
    case ObjectKind::kBuilding:
      return "building";
    case ObjectKind::kPole:
      return "pole";
    case ObjectKind::kTree:
      return "tree";
    case ObjectKind::kSpeedLimitSign:
      return "speed_limit_sign";
    case ObjectKind::kAdvisoryPlaque:
      return "advisory_plaque";
    case ObjectKind::kDigitalSpeedSign:
      return "digital_speed_sign";
    case ObjectKind::kMessageBoard:
      return "message_board";
  }
  return "unknown";
}

std::string default_class_name(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kCone:
      return "Cone";
    case ObjectKind::kDrum:
      return "Drum";
    case ObjectKind::kBarricade:
      return "Barricade";
    case ObjectKind::kVerticalPanel:
      return "Vertical Panel";
    case ObjectKind::kWarningSign:
    case ObjectKind::kEndSign:
      return "Temporary Traffic Control Sign";
    case ObjectKind::kArrowBoard:
      return "Arrow Board";
    case ObjectKind::kWorkVehicle:
      return "Work Vehicle";
    case ObjectKind::kWorker:
      return "Worker";
    case ObjectKind::kSpeedLimitSign:
    case ObjectKind::kDigitalSpeedSign:
      return "Regulatory Sign";
    case ObjectKind::kAdvisoryPlaque:
      return "Temporary Traffic Control Sign";
    case ObjectKind::kMessageBoard:
      return "Temporary Traffic Control Message Board";
    default:
      return {};
  }
}

const std::vector<std::string>& scenario_preset_names() {
  static const std::vector<std::string> names = {"default",      "short",         "no-workzone", "two-zones",
                                                 "speed-static", "speed-digital", "speed-board", "speed-mixed",
                                                 "speed-degraded", "demo"};
  return names;
}

Result<ScenarioConfig> scenario_preset(const std::string& name, std::uint32_t seed) {
  ScenarioConfig c;
  c.name = name;
  c.seed = seed;
  if (name == "default") {
    // The first sign (z = 220) reaches 12 px at ~120 m, so about 5 s of OUTSIDE precede APPROACHING and
    // the END sign (z = 700) is passed at 35 s, leaving 5 s of OUTSIDE.
    return c;
  }
  if (name == "short") {
    // Far devices (the work vehicle) are detectable from ~270 m, so the zone starts late enough for a few
    // seconds of clean OUTSIDE before the first sign.
    c.duration_s = 20.0;
    ZoneSpec z;
    z.start_m = 250.0;
    z.warning_span_m = 60.0;
    z.warning_signs = 2;
    z.taper_m = 25.0;
    z.work_m = 50.0;
    z.termination_m = 15.0;
    z.end_sign_after_m = 25.0;
    z.device_spacing_m = 10.0;
    z.workers = 2;
    z.vehicles = 1;
    z.in_zone_sign_spacing_m = 40.0;
    c.zones = {z};
    return c;
  }
  if (name == "no-workzone") {
    c.zones.clear();
    return c;
  }
  if (name == "two-zones") {
    c.duration_s = 75.0;
    ZoneSpec second;
    second.start_m = 1120.0;
    second.work_m = 120.0;
    second.workers = 2;
    c.zones = {ZoneSpec{}, second};
    return c;
  }
  if (name.rfind("speed-", 0) == 0 || name == "demo") {
    // 65 mph through one long zone; speed signs from the advance area on, 150 m apart (5 s), each legible
    // for about 1.3-2 s. The demo drive (scripts/demo.sh) has the speed-mixed signs 120 m apart and first
    // ~6 s of plain road before its first advance warning sign is in view.
    const bool demo = name == "demo";
    c.speed_mps = 29.0;
    ZoneSpec z;
    z.start_m = demo ? 520.0 : 330.0;
    z.warning_span_m = 200.0;
    z.work_m = 0.0;  // set below from the number of signs
    z.device_spacing_m = 15.0;
    z.in_zone_sign_spacing_m = 0.0;  // keep the right shoulder for the speed signs
    ScenarioConfig::SpeedSigns sp;
    if (name == "speed-static")
      sp.r2_1 = 4, sp.advisory = 1;
    else if (name == "speed-digital")
      sp.digital = 4, sp.advisory = 1;
    else if (name == "speed-board")
      sp.boards = 4;
    else if (name == "speed-mixed" || demo)
      sp.r2_1 = 2, sp.digital = 1, sp.boards = 1, sp.advisory = 1;
    else if (name == "speed-degraded")
      sp.r2_1 = 2, sp.digital = 2, sp.boards = 1, sp.advisory = 1;
    else
      return fail("unknown scenario '" + name + "'");
    if (demo) sp.spacing_m = 120.0;
    const int n = sp.r2_1 + sp.advisory + sp.digital + sp.boards;
    z.work_m = std::max(150.0, sp.first_m + sp.spacing_m * n + 20.0);
    c.zones = {z};
    c.speed = sp;
    c.duration_s =
        (z.start_m + z.taper_m + z.work_m + z.termination_m + z.end_sign_after_m + 80.0) / c.speed_mps;
    return c;
  }
  std::string known;
  for (const auto& n : scenario_preset_names()) known += (known.empty() ? "" : ", ") + n;
  return fail("unknown scenario '" + name + "' (known: " + known + ")");
}

Scenario build_scenario(const ScenarioConfig& config) {
  Scenario s;
  s.config = config;
  Random rng = Random::stream(config.seed, 1);
  double plain_from = 0.0;
  for (std::size_t i = 0; i < config.zones.size(); ++i) {
    const ZoneSpec& z = config.zones[i];
    const double first = z.start_m - (z.warning_signs > 0 ? z.warning_span_m : 0.0);
    if (first > plain_from) s.segments.push_back({"plain", plain_from, first, -1});
    add_zone(s, rng, z, static_cast<int>(i));
    plain_from = std::max(plain_from, s.segments.back().z_end);
  }
  // Objects beyond the route end are still visible in the last frames.
  const double visible_end = s.route_length_m() + 400.0;
  if (plain_from < s.route_length_m()) s.segments.push_back({"plain", plain_from, s.route_length_m(), -1});
  const auto& sp = config.speed;
  if (sp.r2_1 + sp.advisory + sp.digital + sp.boards > 0) {
    // Its own stream, so drives without speed signs are unchanged by this feature.
    Random speed_rng = Random::stream(config.seed, 6);
    for (std::size_t i = 0; i < config.zones.size(); ++i)
      add_speed_signs(s, speed_rng, sp, config.zones[i], static_cast<int>(i));
  }
  Random scenery_rng = Random::stream(config.seed, 2);
  if (config.scenery) add_scenery(s, scenery_rng, visible_end);
  Random traffic_rng = Random::stream(config.seed, 3);
  for (int i = 0; i < config.traffic_cars; ++i) {
    SceneObject car = make_object(ObjectKind::kCar, traffic_rng.uniform(-0.15, 0.15), 45.0 + 35.0 * i);
    car.speed_mps = config.speed_mps + traffic_rng.uniform(0.5, 2.0);
    car.variant = traffic_rng.bits();
    s.objects.push_back(car);
  }
  return s;
}

nlohmann::json scenario_to_json(const Scenario& s) {
  using nlohmann::json;
  const ScenarioConfig& c = s.config;
  json zones = json::array();
  for (const ZoneSpec& z : c.zones) {
    zones.push_back({{"start_m", z.start_m},
                     {"warning_span_m", z.warning_span_m},
                     {"warning_signs", z.warning_signs},
                     {"taper_m", z.taper_m},
                     {"work_m", z.work_m},
                     {"termination_m", z.termination_m},
                     {"end_sign_after_m", z.end_sign_after_m},
                     {"device_spacing_m", z.device_spacing_m},
                     {"workers", z.workers},
                     {"vehicles", z.vehicles},
                     {"in_zone_sign_spacing_m", z.in_zone_sign_spacing_m},
                     {"arrow_board", z.arrow_board},
                     {"barricade", z.barricade}});
  }
  json segments = json::array();
  for (const Segment& seg : s.segments) {
    segments.push_back(
        {{"kind", seg.kind}, {"z_start", seg.z_start}, {"z_end", seg.z_end}, {"zone", seg.zone}});
  }
  json objects = json::array();
  for (const SceneObject& o : s.objects) {
    json j = {{"kind", kind_name(o.kind)}, {"x", o.x},           {"z", o.z},
              {"width", o.width},          {"height", o.height}, {"elevation", o.elevation}};
    if (!o.class_name.empty()) j["class"] = o.class_name;
    if (o.speed_mps != 0.0) j["speed_mps"] = o.speed_mps;
    if (o.depth != 0.0) j["depth"] = o.depth;
    if (!o.text.empty()) j["text"] = o.text;
    if (!o.text_b.empty()) j["text_b"] = o.text_b;
    if (o.speed_mph != 0) j["speed_mph"] = o.speed_mph;
    if (o.zone >= 0) j["zone"] = o.zone;
    if (o.role == ZoneRole::kAdvanceWarning) j["role"] = "advance_warning";
    if (o.role == ZoneRole::kChannelizer) j["role"] = "channelizer";
    if (o.role == ZoneRole::kEndOfZone) j["role"] = "end_of_zone";
    objects.push_back(std::move(j));
  }
  return {{"name", c.name},
          {"seed", c.seed},
          {"speed_mps", c.speed_mps},
          {"duration_s", c.duration_s},
          {"traffic_cars", c.traffic_cars},
          {"scenery", c.scenery},
          {"zones", std::move(zones)},
          {"segments", std::move(segments)},
          {"objects", std::move(objects)}};
}

}  // namespace workzone::synth
