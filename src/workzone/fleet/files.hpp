#pragma once
// Small file helpers of the fleet folder: whole-file writes that are either absent or complete.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "workzone/core/result.hpp"

namespace workzone::fleet {

/// Writes `content` to a temporary name beside `path`, flushes it to disk and renames it over `path`, so a
/// reader sees the old file or the new one, never a part.
Status write_file_atomic(const std::string& path, const std::string& content);

/// write_file_atomic of the JSON, indented, with a final newline.
Status write_json_atomic(const std::string& path, const nlohmann::json& value);

/// The file's JSON; an error names the file (missing, unreadable or not JSON).
Result<nlohmann::json> read_json_file(const std::string& path);

/// Whole file as a string; nullopt when it cannot be read.
std::optional<std::string> read_text_file(const std::string& path);

/// Appends one line with a single write(2) on an O_APPEND descriptor, so lines from concurrent writers
/// on one machine never interleave.
Status append_line(const std::string& path, const std::string& line);

/// This machine's short host name ("" when unknown).
std::string host_name();

/// The current UTC time as ISO 8601 ("2024-05-01T12:00:00Z").
std::string utc_now();

}  // namespace workzone::fleet
