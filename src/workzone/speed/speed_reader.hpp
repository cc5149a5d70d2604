#pragma once
// The speed-reading stage: OCR on sign candidates (and now and then on the whole frame), decoupled from the
// per-frame loop. Live sources use a worker thread with a one-slot mailbox, so the loop never waits for
// OCR; replay and offline runs read inline on every k-th frame, so their results are reproducible. The
// emulated mode reads inline too, but with the live timing, to measure the live path reproducibly.
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/core/result.hpp"
#include "workzone/core/types.hpp"
#include "workzone/speed/ocr.hpp"
#include "workzone/speed/sign_reader.hpp"
#include "workzone/speed/speed_reader_config.hpp"

namespace workzone {

/// A region worth reading, in native-frame pixels.
struct SpeedCandidate {
  cv::Rect2f box;
  SignKind kind = SignKind::kStaticSign;
  bool coasted = false;  // the detector's box of a frame or two before (Detection::coasted)
  // Its track's sign would read as it did last time (SignTracker::worth_reading): not read in this pass,
  // so the pass's time goes to the crops that can still tell something.
  bool skip_reading = false;
  // Not a proposal: where this track's sign should be by its motion, the proposals having missed it
  // (SpeedConfig::predict_missed_frames). Its reading counts for that track only; -1 for a proposal.
  int predicted_for_track = -1;
};

/// Maps detector classes to the kind of sign the crop shows; nullopt for classes that carry no text.
/// "Regulatory Sign" is a white rectangle: an R2-1 (whose bare numeral is its limit) or, when its lower
/// part is dark, a digital speed-limit sign.
std::optional<SignKind> candidate_kind(const std::string& class_name);

/// The frame's candidates from its detections (boxes clipped to the frame). Regulatory signs whose lower
/// half is mostly dark become kDigitalSign, which needs the frame's pixels.
std::vector<SpeedCandidate> speed_candidates(const std::vector<Detection>& detections, const cv::Mat& frame);

/// One finished reading: which frame it was taken from, where, and what it says.
struct SpeedReading {
  std::int64_t frame = 0;
  double time_sec = 0.0;
  cv::Rect2f box;  // native-frame pixels: the candidate box, or the text group's box for full-frame reads
  SignKind kind = SignKind::kUnknown;
  bool full_frame = false;  // from the full-frame text-detection pass, not a candidate
  int candidate = -1;       // index into the submitted candidates (-1 for full-frame readings)
  SignReading reading;
};

enum class SpeedReaderMode {
  kSync,   // inline on every sync_every-th submitted frame: deterministic
  kAsync,  // worker thread at ocr_hz on the freshest candidates: never blocks the caller
  // Inline, deterministic, with the live timing in media time: a pass starts at ocr_hz once the previous
  // one is done, costs emulated_crop_ms a crop (the full frame: its own worker, at full_frame_hz, costing
  // emulated_full_frame_ms), and its readings come back when it would have finished.
  kEmulated,
};

struct SpeedReaderStats {
  std::int64_t submitted = 0;       // frames given to submit()
  std::int64_t passes = 0;          // candidate passes run
  std::int64_t full_passes = 0;     // full-frame passes run
  std::int64_t crops_read = 0;      // candidate crops OCR'd
  std::int64_t crops_skipped = 0;   // candidates left out of the passes run (SpeedCandidate::skip_reading)
  std::int64_t jobs_replaced = 0;   // async: pending jobs overwritten by a fresher frame before the worker
  std::int64_t errors = 0;          // OCR errors (the pass is skipped; the run goes on)
  double ocr_seconds = 0.0;         // time inside OCR
  double full_frame_seconds = 0.0;  // of which in full-frame passes

  SpeedReaderStats& operator+=(const SpeedReaderStats& o) {
    submitted += o.submitted;
    passes += o.passes;
    full_passes += o.full_passes;
    crops_read += o.crops_read;
    crops_skipped += o.crops_skipped;
    jobs_replaced += o.jobs_replaced;
    errors += o.errors;
    ocr_seconds += o.ocr_seconds;
    full_frame_seconds += o.full_frame_seconds;
    return *this;
  }
};

/// The pixels read for a candidate `box`: the box grown by a small margin (detector boxes hug the sign face,
/// and DB detection needs a little background around the outer text lines), clipped to the frame.
cv::Rect crop_rect(const cv::Rect2f& box, cv::Size frame);

/// The part of a frame of `frame` size that a full-frame pass reads when it reads the zoom window.
cv::Rect zoom_window(const SpeedConfig& config, cv::Size frame);

class SpeedReader {
 public:
  /// Loads the OCR models; an error when they are missing or broken (callers then run without speed).
  static Result<std::unique_ptr<SpeedReader>> create(std::shared_ptr<InferenceRuntime> runtime,
                                                     const SpeedConfig& config, SpeedReaderMode mode);
  ~SpeedReader();
  SpeedReader(const SpeedReader&) = delete;
  SpeedReader& operator=(const SpeedReader&) = delete;

  /// Hands over one frame. Copies what it needs (crops of the candidates, the whole frame only when a
  /// full-frame pass is due), so `native_frame` may be reused right after. Async: never blocks; a job still
  /// waiting for the worker is replaced. Sync: reads inline when this frame is due. True when this frame
  /// was given to a full-frame pass (its readings, later, carry this frame's number).
  bool submit(std::int64_t frame, double time_sec, const cv::Mat& native_frame,
              const std::vector<SpeedCandidate>& candidates);
  /// Readings finished since the last poll, oldest first. Emulated: those finished by `now_sec` (media time;
  /// the default, after the last frame, takes all).
  std::vector<SpeedReading> poll(double now_sec = std::numeric_limits<double>::infinity());
  /// Async: waits until the worker is idle and the mailbox is empty (end of a finite input), so the last
  /// readings are not lost. Sync: no-op.
  void drain();

  SpeedReaderMode mode() const { return mode_; }
  SpeedReaderStats stats() const;

  struct Job;
  struct Worker;

 private:
  SpeedReader(const SpeedConfig& config, SpeedReaderMode mode, std::vector<std::unique_ptr<Ocr>> ocrs);
  std::unique_ptr<Worker> start_worker(std::unique_ptr<Ocr> ocr, double hz);
  static void run_job(Job& job, SignReader& reader, std::vector<SpeedReading>& out, SpeedReaderStats& stats);
  /// One candidate crop (pooled for LED kinds): LED text by its line reader (an empty reading when it finds
  /// no panel or lit lines, unless `strokes_if_no_layout`), anything else (and, with `strokes_if_no_value`, a
  /// digital sign whose panel read no value) by text detection and recognition.
  static Result<SignReading> read_candidate(SignReader& reader, cv::Mat image, SignKind kind,
                                            bool strokes_if_no_value, bool strokes_if_no_layout);
  /// read_crop, and for a digital sign without a value its lower panel recognised as one line.
  static Result<SignReading> read_crop_with_panel(SignReader& reader, const cv::Mat& image, SignKind kind);

  SpeedConfig config_;
  SpeedReaderMode mode_;
  std::unique_ptr<Ocr> ocr_;  // sync only: async workers own theirs
  std::unique_ptr<SignReader> reader_;
  // Recent crops per LED candidate (caller thread only), for the multi-frame reconstruction.
  struct LedHistory {
    cv::Rect2f box;
    std::vector<cv::Mat> crops;
    std::int64_t last_frame = 0;
  };
  std::vector<LedHistory> led_;
  double last_full_time_ = -1e9;
  std::int64_t full_passes_posted_ = 0;  // numbers the full-frame passes, for SpeedConfig::window_every
  // Async only: candidates at ocr_hz, and the full frame at full_frame_hz (none when it is 0).
  std::unique_ptr<Worker> candidate_worker_;
  std::unique_ptr<Worker> full_worker_;
  // Sync and emulated state (caller thread only).
  std::vector<SpeedReading> ready_;
  SpeedReaderStats sync_stats_;
  // Emulated: when each emulated worker may start its next pass (media seconds: free, and a period after
  // its last start), the readings not finished yet with the time they will be, and the frame rate seen.
  struct EmulatedWorker {
    double ready = -std::numeric_limits<double>::infinity();
  };
  EmulatedWorker emulated_candidates_, emulated_full_;
  std::vector<std::pair<double, SpeedReading>> in_flight_;
  double emulated_last_time_ = -std::numeric_limits<double>::infinity();
  double emulated_frame_interval_ = 0.0;
  void submit_emulated(Job& job, double time_sec);
};

}  // namespace workzone
