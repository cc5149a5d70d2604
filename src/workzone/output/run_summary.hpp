#pragma once
// What a run did, as summary.json records it; the last thing every sink sees (FrameSink::finish).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "workzone/speed/speed_reader.hpp"
#include "workzone/verify/crop_verifier.hpp"

namespace workzone {

struct RunSummary {
  std::string input_description;
  std::string detector;  // which detector ran ("replay:<file>" when replaying)
  std::string verifier = "none";
  std::string crop_verifier = "none";  // the learned crop verifier that re-scored proposals, if any
  CropVerifierStats crop_verifier_stats;
  std::string preset;       // temporal preset in force ("paper" or "cue")
  std::int64_t frames = 0;  // processed frames
  double seconds_wall = 0.0;
  double seconds_media = 0.0;                // first to last processed frame time
  std::array<double, 4> seconds_in_state{};  // by ZoneState, media time
  int transitions = 0;
  bool speed_reading = false;       // OCR ran on this input
  std::string speed_mode;           // "sync (every 5th frame)" / "async (3 Hz)"
  std::string speed_warning;        // why speed reading is off (models missing, no pixels, ...)
  int speed_limits_confirmed = 0;   // regulatory limit changes to a value (not clears)
  std::int64_t speed_readings = 0;  // OCR readings produced
  SpeedReaderStats speed_ocr;       // how much OCR ran (a live source reads what the worker keeps up with)

  // Scene verification and scene context. `verifier` above names the SceneVerifier ("none", "clip", ...).
  std::int64_t verifier_calls = 0;     // frames the verifier actually ran on (gate and cadence)
  std::string scene_context = "none";  // scene-context classifier ("none" or "onnx:<file>")
  int scene_context_changes = 0;       // smoothed-label changes (each switched the temporal preset)

  // How the run ended: no error = it processed its whole input ("complete": true).
  std::optional<std::string> error;  // why it stopped early (an input or output error, a signal)

  double fps() const { return seconds_wall > 0 ? static_cast<double>(frames) / seconds_wall : 0.0; }
  bool complete() const { return !error.has_value(); }
  std::string one_line() const;
};

/// summary.json's object.
nlohmann::json summary_json(const RunSummary& summary);

}  // namespace workzone
