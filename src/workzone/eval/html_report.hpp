#pragma once
// `workzone report`: one self-contained HTML page (inline base64 images, no external assets) from a run
// directory holding what `workzone eval`, `calibrate` and `ablate` wrote.
#include <string>

#include "workzone/core/result.hpp"

namespace workzone::eval {

std::string base64_encode(const std::string& bytes);

/// Builds the page from RUN_DIR: metrics.json (tables), calibration.json, ablation.json, and every
/// .png/.jpg below it (plots first, then other images such as transition-frame thumbnails).
Result<std::string> build_html_report(const std::string& run_dir);

}  // namespace workzone::eval
