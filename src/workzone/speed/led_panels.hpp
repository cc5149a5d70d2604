#pragma once
// Proposals for LED message boards no detector reported: a PCMS face is a dark, nearly unsaturated
// rectangle lit by a few bright dots. Found on a half-resolution frame (about a millisecond), they join the
// detector's candidates as message boards, so a board is read from the frames where it is still small and
// both of its phases are seen. Being a message board, a proposal yields a limit only through the board vote,
// which needs a SPEED LIMIT phase read on the same board: the law-aware rules are unchanged.
#include <vector>

#include <opencv2/core.hpp>

#include "workzone/speed/half_res.hpp"

namespace workzone {

struct LedPanelConfig {
  int dark_level = 60;           // grey level below which a pixel is the unlit panel
  int lit_level = 110;           // grey level above which a pixel is a lit LED (in a daylight frame)
  double min_height_px = 14.0;   // native pixels; smaller panels are far from legible
  double max_height_frac = 0.4;  // of the frame height
  double min_aspect = 0.8;       // width / height: a board face ~2, a digital sign panel 1-1.6 with its frame
  double max_aspect = 4.0;
  // A dark panel with white above it is a digital sign's only when it is shaped like one: a digital sign's
  // panel holds two digits (1.2-1.3 wide for 1 tall with its frame, in the generated drives), a board's face
  // is about 2. A board in front of a white building had the facade above it taken for a digital sign's
  // legend, was proposed as a digital sign 1.75 times its height, read as one and lost its value phase live
  // (unseen mixed seed 745, and board seed 743 in its last legend frames). Proposals on 35 unseen and dev
  // board, digital, mixed and degraded drives: legible boards of 30 px or more proposed as boards at IoU 0.5
  // 1173 -> 1186 of 1609 frames (as digital signs only: 16 -> 3), digital signs at IoU 0.3 1250 -> 1249 of
  // 2234. Below digital_shape_min_px the shape is no test: a night R2-1's numerals, 10-15 px tall, are
  // taken for a panel with the legend's white above (unseen degraded seed 797), as a digital sign's they
  // left its track printed, as a board's they made it a board's and its regulatory readings started another
  // track. With the shape judged from 30 px only, the proposals above differ from before in 22 boxes.
  double max_digital_aspect = 1.7;
  double digital_shape_min_px = 30.0;  // native pixels, the panel's height
  double min_fill = 0.8;               // dark or lit pixels / box (the panel with its text)
  // The same below a white legend band, where the band already says "sign": blurred (1-1.4 px), lit
  // numerals and unlit panel mix into greys that are neither (0.56 of the panel of a 65 px sign blurred
  // 1.4 px). Dev drives: at 0.5 digital signs 47 -> 48 of 60; at 0.4 with speed_reader's single-crop retry
  // 53 of 60, on degraded drives 2 -> 8 of 30; no limit matching no sign.
  double face_min_fill = 0.4;
  // White pixels / box of that legend band. Its text is dark, and at night mostly the band's rim is white:
  // 0.25-0.5 for a 30-60 px sign on a generated night drive. Dev night drives: 0.4 read 6 of 25 regulatory
  // signs, 0.25 10 (daylight digital drives 20 of 20 either way).
  double legend_min_fill = 0.25;
  double min_dark = 0.3;  // dark pixels / box: mostly unlit
  double min_lit = 0.01;  // lit pixels / box: an unlit dark rectangle (window, tyre) is no board
  double max_lit = 0.6;
  // White pixels / box: white LEDs are dots, an R2-1's face around its numerals is not. Measured on dev
  // drives (speed-digital seeds 11-13, frames with signs 25-90 px): 0.2 proposed 153 of 440 digital-sign
  // frames, 0.4 189 (1.0: 195), each hitting 1 of 67 frames of other signs.
  double max_white = 0.2;
};

struct LedPanel {
  cv::Rect2f box;        // native-frame pixels
  bool digital = false;  // a white face with a legend above the panel: a digital speed-limit sign, and
                         // `box` covers the whole sign (legend and panel)
};

/// Dark panels with lit dots, largest first.
std::vector<LedPanel> led_panel_proposals(const cv::Mat& bgr, const LedPanelConfig& config = {});
std::vector<LedPanel> led_panel_proposals(const HalfResHsv& hsv, const LedPanelConfig& config = {});

}  // namespace workzone
