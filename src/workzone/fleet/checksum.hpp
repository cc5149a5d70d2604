#pragma once
// SHA-256 of files and strings (OpenSSL), for the plan's per-video checksum and the settings' identity.
#include <string>

#include "workzone/core/result.hpp"

namespace workzone::fleet {

/// Lower-case hex SHA-256 of a file's bytes; an error names the file when it cannot be read.
Result<std::string> sha256_file(const std::string& path);

/// Lower-case hex SHA-256 of `bytes`.
std::string sha256_string(const std::string& bytes);

}  // namespace workzone::fleet
