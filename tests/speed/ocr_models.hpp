#pragma once
// Shared by the speed tests that need the PP-OCR models: skip with a message when setup has not run.
#include <filesystem>

#include <gtest/gtest.h>

#include "workzone/speed/ocr.hpp"

namespace workzone {

inline bool models_present() {
  const auto dir = std::filesystem::path(ocr_model_dir(OcrConfig{}));
  return std::filesystem::exists(dir / "ch_PP-OCRv4_rec_infer.onnx") &&
         std::filesystem::exists(dir / "ch_PP-OCRv4_det_infer.onnx") &&
         std::filesystem::exists(dir / "ppocr_keys_v1.txt");
}

}  // namespace workzone

#define REQUIRE_MODELS()                                                                            \
  if (!::workzone::models_present())                                                                \
  GTEST_SKIP() << "PP-OCR models missing in " << ::workzone::ocr_model_dir(::workzone::OcrConfig{}) \
               << " (run scripts/setup.sh)"
