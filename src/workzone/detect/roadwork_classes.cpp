#include "workzone/detect/roadwork_classes.hpp"

#include <filesystem>
#include <map>

#include <yaml-cpp/yaml.h>

namespace workzone {

const std::vector<std::string>& roadwork_class_names() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names = {"Police Officer",
                                      "Police Vehicle",
                                      "Cone",
                                      "Fence",
                                      "Drum",
                                      "Barricade",
                                      "Barrier",
                                      "Work Vehicle",
                                      "Vertical Panel",
                                      "Arrow Board",
                                      "Tubular Marker",
                                      "Bike Lane",
                                      "Work Equipment",
                                      "Worker",
                                      "Temporary Traffic Control Message Board",
                                      "Temporary Traffic Control Sign"};
    const char* suffixes[] = {"left arrow",
                              "right arrow",
                              "up arrow",
                              "left chevron",
                              "right lane ends sign",
                              "two lane shift arrows",
                              "right chevron",
                              "lane shift arrow",
                              "up diagonal right arrow",
                              "left lane ends sign",
                              "bent left arrow",
                              "flagger",
                              "bent right arrow",
                              "no left turn",
                              "pedestrian: right arrow",
                              "pedestrian: left arrow",
                              "up diagonal left arrow",
                              "pedestrian",
                              "no right turn",
                              "bi-directional arrow",
                              "two upward diagonal arrows",
                              "curved right arrow",
                              "down diagonal left arrow",
                              "do not enter sign",
                              "worker",
                              "bicycle",
                              "two downward diagonal arrows",
                              "curved left arrow",
                              "curved left and curved right arrow",
                              "work vehicle",
                              "traffic signal",
                              "up arrow / stop sign"};
    for (const char* s : suffixes) names.push_back(std::string("Temporary Traffic Control Sign: ") + s);
    return names;
  }();
  return kNames;
}

Result<std::vector<std::string>> load_class_names(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) return fail(path + ": class-names file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    return fail(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  YAML::Node names = root.IsMap() && root["names"] ? root["names"] : root;
  std::vector<std::string> out;
  if (names.IsSequence()) {
    for (const auto& n : names) {
      if (!n.IsScalar()) return fail(path + ": class names must be strings");
      out.push_back(n.Scalar());
    }
  } else if (names.IsMap()) {
    std::map<int, std::string> by_index;
    for (const auto& kv : names) {
      int idx = -1;
      if (!YAML::convert<int>::decode(kv.first, idx) || idx < 0 || !kv.second.IsScalar())
        return fail(path + ": names must map class indices (0, 1, ...) to strings");
      by_index[idx] = kv.second.Scalar();
    }
    int expected = 0;
    for (const auto& [idx, name] : by_index) {
      if (idx != expected++)
        return fail(path + ": class index " + std::to_string(expected - 1) + " is missing");
      out.push_back(name);
    }
  } else {
    return fail(path + ": expected a list of class names or a 'names' mapping");
  }
  if (out.empty()) return fail(path + ": no class names");
  return out;
}

}  // namespace workzone
