#pragma once
// Proposals for white regulatory signs no detector reported: the training-free cue detector works on a
// 360 px wide frame, where an R2-1 20-45 px tall (the first second it is legible at 65 mph) is a blob of
// 8-16 px it rarely proposes. Found on a half-resolution frame, they join the candidates as signs of
// unknown type, so their text counts only with its SPEED LIMIT legend (a bare numeral on an unidentified
// white rectangle is no limit): the law-aware rules are unchanged.
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/speed/half_res.hpp"

namespace workzone {

struct WhiteSignConfig {
  double min_height_px = 16.0;  // native pixels; below this nothing on an R2-1 is legible
  // By day the detector proposes larger signs itself (the stage skips proposals it covers); at night it
  // rarely does, and a night R2-1 is 60-130 px tall in its last 10 frames, the ones that carry its track
  // to 15 frames. 60 -> 150 on dev degraded seeds 11-25: 34 -> 37 of 75 (night 7 -> 9 of 15,
  // rain+night+blur 4 -> 5 of 10); static, boards, mixed (seeds 11-15) unchanged, no measurable CPU cost.
  double max_height_px = 150.0;
  double min_aspect = 1.05;  // height / width: an R2-1 is 24 x 30 in (1.25)
  double max_aspect = 1.6;
  double min_fill = 0.35;  // white / box (the rest is text: a 20 px R2-1 is 0.38-0.5 white at half size)
  double min_text = 0.08;  // non-white pixels / inner box: a blank white panel (a truck) has no text
  double max_text = 0.75;
  double max_ring_white = 0.5;  // white just around the box: a face has edges, a facade does not
};

/// White rectangles with dark text, largest first, in native-frame pixels.
std::vector<cv::Rect2f> white_sign_proposals(const cv::Mat& bgr, const WhiteSignConfig& config = {});
std::vector<cv::Rect2f> white_sign_proposals(const HalfResHsv& hsv, const WhiteSignConfig& config = {});

}  // namespace workzone
