#include "workzone/output/timeline_writer.hpp"

#include <cstdio>

namespace workzone {
namespace {
template <typename T>
std::string opt(const std::optional<T>& v) {
  if (!v) return "";
  if constexpr (std::is_floating_point_v<T>) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", *v);
    return buf;
  } else {
    return std::to_string(*v);
  }
}
}  // namespace

const char* TimelineWriter::header() {
  return "frame,time_sec,state,c_yolo,c_fused,c_ema,c_clip,detections,speed_limit_mph,speed_source,"
         "speed_confidence,speed_confirmed_frame,pending_limit_mph,advisory_mph,conditional";
}

Result<TimelineWriter> TimelineWriter::create(const std::string& path) {
  TimelineWriter w;
  w.path_ = path;
  w.out_ = std::make_unique<std::ofstream>(path, std::ios::trunc);
  if (!*w.out_) return fail(path + ": cannot create timeline file");
  *w.out_ << header() << '\n';
  w.out_->flush();
  return w;
}

Status TimelineWriter::write(const TemporalOutput& r, std::size_t detections, const SpeedColumns& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%lld,%.6f,%s,%.6f,%.6f,%.6f,", static_cast<long long>(r.frame), r.time_sec,
                to_string(r.state), r.c_yolo, r.c_fused, r.c_ema);
  *out_ << buf << opt(r.c_clip) << ',' << detections << ',' << opt(s.speed_limit_mph) << ',' << s.speed_source
        << ',' << opt(s.speed_confidence) << ',' << opt(s.speed_confirmed_frame) << ','
        << opt(s.pending_limit_mph) << ',' << opt(s.advisory_mph) << ',' << s.conditional << '\n';
  out_->flush();
  if (!*out_) return fail(path_ + ": write failed");
  return {};
}

}  // namespace workzone
