#include "workzone/output/file_sinks.hpp"

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace workzone {
namespace fs = std::filesystem;

Result<std::unique_ptr<TimelineSink>> TimelineSink::create(const std::string& path) {
  auto w = TimelineWriter::create(path);
  if (!w) return tl::unexpected(w.error());
  return std::unique_ptr<TimelineSink>(new TimelineSink(std::move(*w)));
}

Status TimelineSink::write(const FrameResult& f) {
  return writer_.write(f.temporal, f.perception.detections.size(), f.speed.columns);
}

Result<std::unique_ptr<EventsSink>> EventsSink::create(const std::string& path) {
  auto w = EventWriter::create(path);
  if (!w) return tl::unexpected(w.error());
  return std::unique_ptr<EventsSink>(new EventsSink(std::move(*w)));
}

Status EventsSink::write(const FrameResult& f) {
  Status st;
  if (f.scene_context)
    st = writer_.write_scene_context(f.perception.frame, f.perception.time_sec, f.scene_context->label,
                                     f.scene_context->probability);
  if (st && f.temporal.transition) st = writer_.write_transition(f.temporal);
  for (const auto& e : f.speed.events)
    if (st) st = writer_.write(e);
  return st;
}

Status EventsSink::write_late(const SpeedStepOutput& late) {
  Status st;
  for (const auto& e : late.events)
    if (st) st = writer_.write(e);
  return st;
}

Result<std::unique_ptr<PerceptionSink>> PerceptionSink::create(const std::string& path) {
  auto w = PerceptionWriter::create(path);
  if (!w) return tl::unexpected(w.error());
  return std::unique_ptr<PerceptionSink>(new PerceptionSink(std::move(*w)));
}

Status PerceptionSink::write(const FrameResult& f) { return writer_.write(f.perception); }

Status ThumbnailSink::write(const FrameResult& f) {
  if (!f.temporal.transition || f.image.empty()) return {};
  const fs::path dir = dir_;
  std::error_code ec;
  fs::create_directories(dir, ec);
  cv::Mat small;
  const double scale = 320.0 / std::max(1, f.image.cols);
  cv::resize(f.image, small, cv::Size(), scale, scale, cv::INTER_AREA);
  const TemporalOutput& row = f.temporal;
  const std::string name = std::to_string(row.frame) + "_" + to_string(row.transition->from) + "-" +
                           to_string(row.transition->to) + ".jpg";
  if (!cv::imwrite((dir / name).string(), small))
    return fail((dir / name).string() + ": cannot write thumbnail");
  return {};
}

Result<std::unique_ptr<SpeedReadingsSink>> SpeedReadingsSink::create(const std::string& path) {
  auto out = std::make_unique<std::ofstream>(path, std::ios::trunc);
  return std::unique_ptr<SpeedReadingsSink>(new SpeedReadingsSink(path, std::move(out)));
}

Status SpeedReadingsSink::write_readings(const SpeedStepOutput& speed) {
  if (speed.readings.empty()) return {};
  for (const auto& r : speed.readings) *out_ << r.dump() << '\n';
  out_->flush();
  return {};
}

Status SpeedReadingsSink::write(const FrameResult& f) { return write_readings(f.speed); }

Status SpeedReadingsSink::write_late(const SpeedStepOutput& late) { return write_readings(late); }

Status OverlaySink::write(const FrameResult& f) {
  if (f.image.empty() || !video_) return {};
  return video_->write(renderer_.render(f.image, f.perception.detections, f.temporal, f.speed.columns));
}

Status OverlaySink::finish(const RunSummary&) {
  if (!video_) return {};
  Status st = video_->close();  // closing the writer writes the container's index
  video_.reset();
  return st;
}

Status SummarySink::finish(const RunSummary& summary) {
  std::ofstream s(path_);
  s << summary_json(summary).dump(2) << '\n';
  return {};
}

}  // namespace workzone
