#pragma once
// Inputs of the evaluation harness, read exactly as the reference `workzone_metrics` does (reference-
// implementation §4.1), with errors naming the file and line instead of Python tracebacks.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "workzone/core/result.hpp"

namespace workzone::eval {

/// Inclusive frame interval [start, end].
struct Interval {
  std::int64_t start = 0;
  std::int64_t end = 0;
};

/// State name (lower case: outside, approaching, inside, exiting; other labels pass through) -> intervals,
/// normalised (start <= end) and sorted by (start, end).
using StateIntervals = std::map<std::string, std::vector<Interval>>;

/// Video key (e.g. "boston_..._snippet.mp4") -> annotated intervals.
using GroundTruth = std::map<std::string, StateIntervals>;

/// Optional per-row curves of a timeline, kept for plots (empty when the column is absent).
struct TimelineCurves {
  std::vector<std::int64_t> frame;
  std::vector<double> c_yolo;
  std::vector<double> c_ema;
};

struct VideoPrediction {
  StateIntervals states;
  std::optional<double> fps;  // median of dframe/dtime; none without time_sec (as the reference)
  std::string source;         // file it came from, for messages
  TimelineCurves curves;
};

using Predictions = std::map<std::string, VideoPrediction>;

/// Reads the reference annotation layout: {video: {state: [[start, end], ...] | null}}.
Result<GroundTruth> read_ground_truth(const std::string& path);
Result<GroundTruth> parse_ground_truth(const std::string& text, const std::string& source_name);

/// One timeline CSV (header names case-insensitive; needs `frame` and `state`, `time_sec` optional),
/// filled sample-and-hold from frame 0 to the last row.
Result<VideoPrediction> read_timeline_csv(const std::string& path);
Result<VideoPrediction> parse_timeline_csv(const std::string& text, const std::string& source_name);

/// Builds a prediction from per-row (frame, label) samples, sample-and-hold, as the CSV reader does.
VideoPrediction prediction_from_samples(const std::vector<std::int64_t>& frames,
                                        const std::vector<std::string>& labels, std::optional<double> fps);

/// Reference label normalisation: lower case, then out/approach/in/exit ->
/// outside/approaching/inside/exiting.
std::string normalise_state_label(const std::string& label);

/// Reference video key of a timeline file: stem minus a leading "sota_", minus the first matching suffix
/// of (_timeline_fusion, _timeline, _calibrated), plus ".mp4". Our run layout `<stem>/timeline.csv` maps
/// to `<stem>.mp4`.
std::string video_key_for_timeline(const std::string& path);

struct PredictionReadOptions {
  // The reference scans a directory for *_timeline*.csv and falls back to *.csv only when none matched,
  // so sota_*.csv files in a mixed directory are silently ignored. By default every timeline-like file
  // is read; set this to reproduce the reference's selection.
  bool reference_file_selection = false;
};

/// Predictions from a timeline CSV, a directory of them, or the reference JSON form
/// {video: {fps, states: {...}}}.
Result<Predictions> read_predictions(const std::string& path, const PredictionReadOptions& options = {});
Result<Predictions> parse_prediction_json(const std::string& text, const std::string& source_name);

/// 1-based line of byte `offset` in `text` (for error messages).
std::int64_t line_of_offset(const std::string& text, std::size_t offset);

}  // namespace workzone::eval
