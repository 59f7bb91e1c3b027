#pragma once
// Number text of the CLI's result writers (bench, sweep, experiment, regions); the statistics
// themselves are the core's (recede/statistics.hpp).
#include <string>

#include <recede/statistics.hpp>

namespace recede::cli {

/// A JSON number with `digits` significant digits; null for NaN and infinities.
inline std::string json_number(double v, int digits = 6) {
  return format_number(v, digits, "null");
}

}  // namespace recede::cli
