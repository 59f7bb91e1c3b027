#pragma once
// Reading model input files (URDF, SRDF) within the bounds of check_model_file.
#include <filesystem>
#include <string>
#include <string_view>

namespace recede::detail {

/// The whole file, after check_model_file; ConfigError naming the file when it cannot be read.
std::string read_model_file(const std::filesystem::path& file, std::string_view what);

}  // namespace recede::detail
