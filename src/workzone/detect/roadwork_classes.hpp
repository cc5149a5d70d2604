#pragma once
#include <string>
#include <vector>

#include "workzone/core/result.hpp"

namespace workzone {

/// The 48 ROADWork classes in YOLO training order (reference implementation §2; COCO id 15
/// "Other Roadwork Objects" dropped, two names edited for YOLO).
const std::vector<std::string>& roadwork_class_names();

/// Reads class names from YAML: a list, `names: [..]`, or `names: {0: a, 1: b}` (Ultralytics data files).
Result<std::vector<std::string>> load_class_names(const std::string& path);

}  // namespace workzone
