#include "workzone/output/run_summary.hpp"

#include <cstdio>

namespace workzone {

std::string RunSummary::one_line() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%lld frames (%.1f s of input) in %.2f s = %.1f fps | OUTSIDE %.1f s, APPROACHING %.1f s, "
                "INSIDE %.1f s, "
                "EXITING %.1f s | %d transitions | detector %s (preset %s), crop verifier %s, verifier %s, "
                "scene context %s",
                static_cast<long long>(frames), seconds_media, seconds_wall, fps(), seconds_in_state[0],
                seconds_in_state[1], seconds_in_state[2], seconds_in_state[3], transitions, detector.c_str(),
                preset.c_str(), crop_verifier.c_str(), verifier.c_str(), scene_context.c_str());
  std::string line = buf;
  if (speed_reading)
    line += " | speed " + speed_mode + ": " + std::to_string(speed_limits_confirmed) + " limits confirmed";
  else
    line += " | speed reading off" + (speed_warning.empty() ? std::string() : " (" + speed_warning + ")");
  return line;
}

nlohmann::json summary_json(const RunSummary& s) {
  nlohmann::json j = {{"input", s.input_description},
                      {"detector", s.detector},
                      {"verifier", s.verifier},
                      {"verifier_calls", s.verifier_calls},
                      {"crop_verifier",
                       {{"model", s.crop_verifier},
                        {"proposals", s.crop_verifier_stats.proposals},
                        {"classified", s.crop_verifier_stats.classified},
                        {"rejected", s.crop_verifier_stats.rejected}}},
                      {"scene_context", s.scene_context},
                      {"scene_context_changes", s.scene_context_changes},
                      {"preset", s.preset},
                      {"frames", s.frames},
                      {"seconds_wall", s.seconds_wall},
                      {"seconds_media", s.seconds_media},
                      {"fps", s.fps()},
                      {"transitions", s.transitions},
                      {"seconds_in_state",
                       {{"OUTSIDE", s.seconds_in_state[0]},
                        {"APPROACHING", s.seconds_in_state[1]},
                        {"INSIDE", s.seconds_in_state[2]},
                        {"EXITING", s.seconds_in_state[3]}}}};
  j["speed"] = {{"enabled", s.speed_reading},
                {"mode", s.speed_mode},
                {"limits_confirmed", s.speed_limits_confirmed},
                {"readings", s.speed_readings},
                {"ocr_passes", s.speed_ocr.passes},
                {"ocr_full_frame_passes", s.speed_ocr.full_passes},
                {"ocr_crops_read", s.speed_ocr.crops_read},
                {"ocr_crops_skipped", s.speed_ocr.crops_skipped},
                {"ocr_jobs_replaced", s.speed_ocr.jobs_replaced},
                {"ocr_errors", s.speed_ocr.errors},
                {"ocr_seconds", s.speed_ocr.ocr_seconds},
                {"ocr_full_frame_seconds", s.speed_ocr.full_frame_seconds}};
  if (!s.speed_warning.empty()) j["speed"]["warning"] = s.speed_warning;
  j["complete"] = s.complete();
  if (s.error) j["error"] = *s.error;
  return j;
}

}  // namespace workzone
