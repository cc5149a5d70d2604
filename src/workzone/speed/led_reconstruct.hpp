#pragma once
// Multi-frame reconstruction of LED signs and message boards. PWM flicker and rolling shutter leave rows
// or segments dark in single frames; aligning a few consecutive crops and pooling them over time restores
// the characters (field-notes A6).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/speed/text_geometry.hpp"

namespace workzone {

enum class LedPooling { kMedian, kMax };

/// Aligns each crop to the middle one (resized to its size) by phase correlation (translation only).
std::vector<cv::Mat> align_crops(const std::vector<cv::Mat>& crops);

/// Per-pixel median (the paper's choice) or maximum of aligned 8-bit BGR crops. The maximum suits
/// bright-on-dark LEDs: a segment lit in any frame is lit in the result.
cv::Mat pool_crops(const std::vector<cv::Mat>& aligned, LedPooling pooling);

/// Per-character vote across several reads of one sign: reads of the most common length vote per position,
/// weighted by character confidence. Returns an empty text when there is nothing to vote on.
DecodedText vote_characters(const std::vector<DecodedText>& reads);

}  // namespace workzone
