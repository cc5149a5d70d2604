#pragma once
#include <string>
#include <type_traits>

namespace workzone {

struct OcrConfig {
  // Folder holding the PP-OCR files; empty = the models installed by scripts/setup.sh (.deps/models/ppocr).
  std::string model_dir;
  std::string det_model = "ch_PP-OCRv4_det_infer.onnx";
  std::string rec_model = "ch_PP-OCRv4_rec_infer.onnx";
  std::string keys = "ppocr_keys_v1.txt";
  // Detection input long side (multiples of 32). 960 is PaddleOCR's default; 640 is ~2.5x faster but loses
  // signs under ~25 px text height in a 1280-wide frame.
  int det_max_side = 960;
  // DB binarisation threshold on the probability map (PaddleOCR: 0.3).
  double det_threshold = 0.3;
  // Boxes whose mean probability is below this are dropped (PaddleOCR: 0.5 for v4; 0.6 in older docs).
  double det_box_threshold = 0.5;
  // DB boxes are shrunk text kernels; unclip distance = area * ratio / perimeter. Larger includes more
  // margin, which helps tight glyphs but merges neighbouring lines.
  double det_unclip_ratio = 1.5;
  // Recognition input height is fixed by the model; width is dynamic, at least rec_min_width and at most
  // rec_max_width (longer lines are squeezed). PaddleOCR pads to 320, its training width, but a sign's lines
  // are short: a numeral is ~100 px wide at height 48, so most of a 320 px input is padding the model still
  // computes. 160 reads a numeral in 10.3 ms instead of 21.2 (bench/ocr_bench.cpp). The shared R2-1 crops
  // read 95/95 at 320, 240, 160 and 96 (64 ms a crop at 160, 90 at 320); sync replays of the 30 unseen
  // drives confirm 112 of 130 signs against 111 (degraded 792's night board 40 and 793's night digital 40
  // gained, 791's night board 25 lost), 10 signs 0.03-0.27 s sooner, none wrong.
  int rec_min_width = 160;
  int rec_max_width = 1600;
  // Crop-scaling: crops shorter than this are upscaled (cubic) before detection, so that 10-20 px digits on
  // a distant sign reach a size the detector was trained on.
  int crop_min_height = 256;
  int threads = 1;  // ONNX Runtime intra-op threads per session
  // Recognition alphabet: "all" decodes each step over the whole PP-OCR vocabulary (Chinese + ASCII),
  // "ascii" over printable ASCII only (US sign legends). Measured with tools/measure_speed.sh (seeds
  // 501-505, 25 drives): identical on static signs (16/20), boards (8/30 passes) and degraded drives (5/25),
  // one digital sign fewer with "ascii" (4/20 vs 5/20), no wrong value either way; 95/95 sign crops both.
  // Small LED digits that decode as CJK noise decode as wrong-looking ASCII instead, which the parser
  // rejects just the same.
  std::string charset = "all";
};

template <typename V, typename C>
void visit_fields(V& v, C& c) requires std::is_same_v<std::remove_const_t<C>, OcrConfig> {
  v.text("model_dir", c.model_dir,
         "Folder with the PP-OCR files; empty = the models scripts/setup.sh installs (.deps/models/ppocr)");
  v.text("det_model", c.det_model, "Text-detection model file in model_dir");
  v.text("rec_model", c.rec_model, "Text-recognition model file in model_dir");
  v.text("keys", c.keys, "Recognition alphabet file in model_dir");
  v.integer(
      "det_max_side", c.det_max_side, 32, 4096,
      "Text-detection input long side in pixels (a multiple of 32); lower is faster but misses small text");
  v.number("det_threshold", c.det_threshold, 0.0, 1.0,
           "Text detection: binarisation threshold on the probability map");
  v.number("det_box_threshold", c.det_box_threshold, 0.0, 1.0,
           "Text detection: boxes with a lower mean probability are dropped");
  v.number("det_unclip_ratio", c.det_unclip_ratio, 0.0, 10.0,
           "Text detection: how far a box is grown around its detected text kernel");
  v.integer("rec_min_width", c.rec_min_width, 16, 4096,
            "Recognition input width at least this many pixels (at the model's height)");
  v.integer("rec_max_width", c.rec_max_width, 16, 8192,
            "Recognition input width at most this; longer lines are squeezed");
  v.integer("crop_min_height", c.crop_min_height, 0, 2048,
            "Crops shorter than this are upscaled before text detection");
  v.integer("threads", c.threads, 1, 64, "ONNX Runtime intra-op threads per OCR session");
  v.choice("charset", c.charset, {"ascii", "all"},
           "Decode over the whole PP-OCR vocabulary (all) or over printable ASCII only (ascii)");
}

}  // namespace workzone
