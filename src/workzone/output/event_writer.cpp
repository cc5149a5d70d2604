#include "workzone/output/event_writer.hpp"

namespace workzone {

Result<EventWriter> EventWriter::create(const std::string& path) {
  EventWriter w;
  w.path_ = path;
  w.out_ = std::make_unique<std::ofstream>(path, std::ios::trunc);
  if (!*w.out_) return fail(path + ": cannot create events file");
  return w;
}

Status EventWriter::write_transition(const TemporalOutput& r) {
  if (!r.transition) return {};
  nlohmann::json j = {{"type", "state"},
                      {"frame", r.frame},
                      {"time_sec", r.time_sec},
                      {"from", to_string(r.transition->from)},
                      {"to", to_string(r.transition->to)},
                      {"reason", r.transition->reason},
                      {"c_yolo", r.c_yolo},
                      {"c_fused", r.c_fused},
                      {"c_ema", r.c_ema}};
  return write(j);
}

Status EventWriter::write_scene_context(std::int64_t frame, double time_sec, const std::string& context,
                                        double probability) {
  return write(nlohmann::json{{"type", "scene_context"},
                              {"frame", frame},
                              {"time_sec", time_sec},
                              {"context", context},
                              {"probability", probability}});
}

Status EventWriter::write(const nlohmann::json& event) {
  *out_ << event.dump() << '\n';
  out_->flush();
  if (!*out_) return fail(path_ + ": write failed");
  return {};
}

}  // namespace workzone
