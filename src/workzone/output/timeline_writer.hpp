#pragma once
// timeline.csv: one row per processed frame, flushed per row. The first columns (frame,time_sec,state) are
// what the reference metrics harness reads; the rest are diagnostics and the law-aware speed fields.
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "workzone/core/result.hpp"
#include "workzone/temporal/temporal_core.hpp"

namespace workzone {

/// Speed-limit fields of a timeline row; empty until the speed stage reports something.
struct SpeedColumns {
  std::optional<int> speed_limit_mph;  // confirmed regulatory limit
  std::string speed_source;            // static_sign | digital_sign | message_board
  std::optional<double> speed_confidence;
  std::optional<std::int64_t> speed_confirmed_frame;
  std::optional<int> pending_limit_mph;  // "SPEED LIMIT 45 AHEAD": announced, not yet in force
  std::optional<int> advisory_mph;       // yellow plaque / SLOW: never a legal limit
  std::string conditional;               // e.g. "workers_present" when the limit has a condition
};

class TimelineWriter {
 public:
  static Result<TimelineWriter> create(const std::string& path);
  Status write(const TemporalOutput& row, std::size_t detections, const SpeedColumns& speed = {});
  static const char* header();

 private:
  std::string path_;
  std::unique_ptr<std::ofstream> out_;
};

}  // namespace workzone
