#pragma once
// Number text of the CLI's result writers (bench, sweep, experiment, regions); the statistics
// themselves are the core's (recede/statistics.hpp).
#include <string>

#include <nlohmann/json.hpp>

#include <recede/statistics.hpp>

namespace recede::cli {

/// A JSON number with `digits` significant digits; null for NaN and infinities.
inline std::string json_number(double v, int digits = 6) {
  return format_number(v, digits, "null");
}

/// `s` as a JSON string literal: quoted, with control characters escaped (invalid UTF-8 becomes
/// U+FFFD).
inline std::string json_string(const std::string& s) {
  return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace recede::cli
