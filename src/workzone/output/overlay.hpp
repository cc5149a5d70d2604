#pragma once
// The overlay video: boxes on the detections that count toward c_yolo, a state banner, the confirmed speed
// limit drawn as a sign, and a scrolling confidence plot (c_yolo and c_ema with the hysteresis thresholds),
// like the paper's confidence figure. The layout is computed before anything is drawn (layout_overlay), so
// that no two texts overlap at any frame size can be checked without looking at pixels.
#include <sys/types.h>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "workzone/core/result.hpp"
#include "workzone/output/timeline_writer.hpp"
#include "workzone/temporal/temporal_core.hpp"

namespace workzone {

struct OverlayConfig {
  double plot_window_s = 10.0;     // seconds of history in the scrolling plot
  double plot_height_frac = 0.16;  // plot band height as a fraction of the frame height
  // Speed-limit sign height as a fraction of the frame height (at least min_sign_px): large enough to read
  // at a glance, drawn top left below the banner where the road is not.
  double sign_height_frac = 0.26;
  int min_sign_px = 64;
  // Labels: the best detection of each cue group gets one ("Drum 0.93 +4": four more boxes in the group),
  // at most this many, most confident first. Every accepted detection gets a box either way.
  int max_labels = 4;
};

/// One text item: its string, the rectangle its glyphs occupy, and how to draw it.
struct OverlayText {
  std::string text;
  cv::Rect box;      // every pixel the text draws lies inside (background included)
  cv::Point origin;  // putText's baseline origin
  int font = 0;      // cv::HersheyFonts
  double scale = 1.0;
  int thickness = 1;
  cv::Scalar colour;
  std::optional<cv::Scalar> background;  // filled behind the text, over the whole box
  enum class Role { kState, kScores, kSign, kPlaque, kLegend, kLabel } role = Role::kLabel;
};

/// A filled rectangle (banner, sign face, plaque, plot band), optionally with an inset border.
struct OverlayPanel {
  cv::Rect box;
  cv::Scalar fill;
  std::optional<cv::Scalar> border;
  int border_px = 0;
  int border_inset = 0;  // pixels between the panel's edge and its border
  double alpha = 1.0;    // < 1 blends the fill over the frame (the plot band)
};

struct OverlayBox {
  cv::Rect box;
  cv::Scalar colour;
  int thickness = 2;
};

/// What one frame's overlay draws. Texts never intersect each other, stay inside the frame, and only the
/// texts that belong to a panel (the sign's legend, the banner's state) lie on it.
struct OverlayLayout {
  cv::Rect banner;
  cv::Rect sign_column;  // the speed sign and its plaques, empty when nothing speed-related is known
  cv::Rect plot;
  std::vector<OverlayPanel> panels;
  std::vector<OverlayBox> boxes;
  std::vector<OverlayText> texts;
};

/// "25 workers_present" (SpeedColumns::conditional) as the words a plaque shows: "WHEN WORKERS PRESENT".
std::string conditional_plaque_text(const std::string& conditional);

/// Lays out one frame's overlay. Boxes are drawn for the detections c_yolo counts: a class of a cue group and
/// a score above 0; a class of no group (the regulatory-sign proposals read by OCR) gets none.
OverlayLayout layout_overlay(cv::Size frame, const std::vector<Detection>& detections,
                             const TemporalOutput& row, const SpeedColumns& speed, const CueScorer& scorer,
                             const OverlayConfig& config);

/// Draws the layout's panels, boxes and texts onto `canvas` (the plot lines are drawn by the renderer).
void draw_layout(cv::Mat& canvas, const OverlayLayout& layout);

class OverlayRenderer {
 public:
  OverlayRenderer(OverlayConfig config, StateMachineConfig thresholds, const CueScorer& scorer)
      : config_(config), thresholds_(thresholds), scorer_(scorer) {}
  /// Draws onto a copy of `frame`.
  cv::Mat render(const cv::Mat& frame, const std::vector<Detection>& detections, const TemporalOutput& row,
                 const SpeedColumns& speed);

 private:
  void draw_plot(cv::Mat& canvas, const cv::Rect& area, double now);

  OverlayConfig config_;
  StateMachineConfig thresholds_;
  const CueScorer& scorer_;
  struct Sample {
    double t, c_yolo, c_ema;
  };
  std::deque<Sample> history_;
};

/// Writes overlay frames as H.264 (yuv420p) in MP4 with the index at the front (faststart), which browsers
/// play and the HTML report embeds. Frames go to the ffmpeg program over a socket; ffmpeg runs in its own
/// process group, so a Ctrl-C meant for workzone does not cut the video short, and should workzone die,
/// ffmpeg sees the end of its input and still finishes a playable file. Without the ffmpeg program it
/// falls back to OpenCV's writer (H.264 too, index at the end). Opens on the first frame (size known then).
class OverlayVideoWriter {
 public:
  OverlayVideoWriter(std::string path, double fps) : path_(std::move(path)), fps_(fps > 0 ? fps : 30.0) {}
  ~OverlayVideoWriter();
  OverlayVideoWriter(const OverlayVideoWriter&) = delete;
  OverlayVideoWriter& operator=(const OverlayVideoWriter&) = delete;

  /// Frames after the first are resized to the first one's size.
  Status write(const cv::Mat& frame);
  /// Finishes the file and reports what went wrong, if anything; further writes are errors.
  Status close();
  /// "ffmpeg (libx264)" or "OpenCV", once open.
  const std::string& encoder() const { return encoder_; }

 private:
  Status open(cv::Size size);
  Status open_ffmpeg(cv::Size size);
  std::string ffmpeg_log() const;

  std::string path_;
  double fps_;
  cv::Size size_;
  bool closed_ = false;
  std::string encoder_;
  int fd_ = -1;      // our end of ffmpeg's stdin
  int log_fd_ = -1;  // ffmpeg's stderr (an unlinked temporary file)
  pid_t pid_ = -1;
  cv::VideoWriter fallback_;
  cv::Mat resized_;
};

}  // namespace workzone
