#pragma once
// events.jsonl: one JSON object per event (state transitions, scene-context changes, speed-limit changes),
// flushed per event.
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "workzone/core/result.hpp"
#include "workzone/temporal/temporal_core.hpp"

namespace workzone {

class EventWriter {
 public:
  static Result<EventWriter> create(const std::string& path);
  /// {"type":"state","frame":..,"time_sec":..,"from":..,"to":..,"reason":..,"c_yolo":..,"c_fused":..,"c_ema":..}
  Status write_transition(const TemporalOutput& row);
  /// {"type":"scene_context","frame":..,"time_sec":..,"context":..,"probability":..}
  Status write_scene_context(std::int64_t frame, double time_sec, const std::string& context,
                             double probability);
  /// Any other event (e.g. a speed-limit change); must carry "type", "frame" and "time_sec".
  Status write(const nlohmann::json& event);

 private:
  std::string path_;
  std::unique_ptr<std::ofstream> out_;
};

}  // namespace workzone
