#pragma once
// Summary statistics and number text, one definition for every writer of results (metrics.json,
// controller summaries, the CLI's benchmark and experiment tables).
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

namespace recede {

/// Nearest-rank percentile: the k-th smallest value with k = ceil(p * n) clamped to [1, n]
/// (p <= 0 gives the minimum, p >= 1 the maximum); `if_empty` when there are no values.
double nearest_rank(std::vector<double> values, double p, double if_empty = std::nan(""));

/// The median: the middle value, the mean of the two middle values for an even count; NaN when
/// empty. (nearest_rank(values, 0.5) is the lower middle value instead.)
double median(std::vector<double> values);

/// `v` as iostream's default (%g-style) format with `digits` significant digits; `non_finite`
/// for NaN and infinities.
std::string format_number(double v, int digits = 6, std::string_view non_finite = "");

}  // namespace recede
