#pragma once
// `workzone report`: one self-contained HTML page (inline base64 images and overlay videos, no external
// assets) from a run directory holding what `workzone run --overlay`, `eval`, `calibrate` and `ablate` wrote.
#include <string>

#include "workzone/core/result.hpp"

namespace workzone::eval {

std::string base64_encode(const std::string& bytes);

/// Builds the page from RUN_DIR: metrics.json (tables), calibration.json, ablation.json, every overlay.mp4
/// below it (a <video>, inlined up to 48 MiB, else linked relative to RUN_DIR), and every .png/.jpg below
/// it (plots first, then other images such as transition-frame thumbnails).
Result<std::string> build_html_report(const std::string& run_dir);

}  // namespace workzone::eval
