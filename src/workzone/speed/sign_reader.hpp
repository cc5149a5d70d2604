#pragma once
// Reads signs in still images or crops: OCR lines grouped into signs, each parsed law-aware.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/core/result.hpp"
#include "workzone/speed/ocr.hpp"
#include "workzone/speed/speed_text.hpp"

namespace workzone {

/// One sign's text: its lines in reading order, joined, and the law-aware class.
struct SignReading {
  std::vector<TextLine> lines;
  std::string text;  // lines joined with spaces
  SpeedText parsed;
  float confidence = 0.0F;  // mean recognition confidence of the lines, weighted by length
  cv::Rect2f box;           // in the input image's pixels
  SignColour colour = SignColour::kUnknown;
};

/// One sign's lines as a reading: their text joined with spaces in the given order, parsed in `context`, with
/// the value's own confidence (SpeedText::value_confidence) taken from its characters.
SignReading make_reading(std::vector<TextLine> lines, const TextContext& context);

/// Dominant background colour of a sign region, ignoring dark (text) pixels: white regulatory, yellow or
/// orange warning, or dark (LED boards).
SignColour estimate_sign_colour(const cv::Mat& bgr_region);
/// The colour of the sign a group of text lines found in a frame is on (`bgr_region`: the lines and a
/// margin): estimate_sign_colour, except that lit text on an LED board's face washed grey by glare is dark
/// (an LED board), though the face looks white.
SignColour estimate_text_colour(const cv::Mat& bgr_region);

/// Groups text lines stacked like the lines of one sign (overlapping columns, small vertical gaps).
std::vector<std::vector<std::size_t>> group_sign_lines(const std::vector<TextLine>& lines);

struct PreparedCrop {
  cv::Mat image;
  double scale = 1.0;  // image pixels per crop pixel
  int pad = 0;         // border added on every side, in image pixels
};

/// Crop-scaling before OCR: upscales a small crop so its height reaches `min_height` and pads it by a
/// replicated border, so text touching the crop edge is still a full DB kernel.
PreparedCrop prepare_crop(const cv::Mat& bgr, int min_height);

class SignReader {
 public:
  explicit SignReader(Ocr& ocr, OcrConfig config) : ocr_(ocr), config_(std::move(config)) {}

  /// A crop of one sign (from the native-resolution frame). For an R2-1 crop a failed read is retried on the
  /// numeral area alone, since the bare numeral of a white regulatory sign is its limit.
  Result<SignReading> read_crop(const cv::Mat& bgr, SignKind kind, SignColour colour = SignColour::kUnknown);

  /// A digital speed-limit sign: the printed legend above the LED panel and the panel's numerals are
  /// recognised as one line each (no text detection). The dot-matrix numerals are read as strokes
  /// (upscaled, blurred by about a dot pitch). Nullopt when the crop shows no LED panel below a white face.
  Result<std::optional<SignReading>> read_digital_sign(const cv::Mat& bgr);

  /// An LED message board: its lit text lines (found by their rows of lit dots) are recognised one by one
  /// as dot-matrix lines (no text detection), top to bottom. Nullopt when the crop shows no lit lines or
  /// more than a board's three.
  Result<std::optional<SignReading>> read_led_board(const cv::Mat& bgr);

  /// A whole photograph or frame: every sign-like text group. Text in the frame's top and bottom bands on a
  /// non-sign background is flagged as a camera overlay and never yields a limit.
  Result<std::vector<SignReading>> read_frame(const cv::Mat& bgr);

  /// read_frame on one window of a frame, upscaled to the text detector's input side (distant signs are
  /// small), with boxes in frame pixels; the overlay bands are those of the whole frame.
  Result<std::vector<SignReading>> read_window(const cv::Mat& bgr, const cv::Rect& window);

  /// A photograph, read without the temporal confirmation video has: read_frame, then every sign reading
  /// with a value or a SPEED LIMIT legend is read again as a crop of its face at crop resolution (the frame
  /// pass sees a 60-100 px sign at the detector's scale). The crop reading replaces it; where the two read
  /// different values (other than the frame pass losing the first digit) the reading is no limit.
  Result<std::vector<SignReading>> read_photo(const cv::Mat& bgr);

 private:
  Ocr& ocr_;
  OcrConfig config_;
};

}  // namespace workzone
