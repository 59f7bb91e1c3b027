#include <recede/statistics.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace recede {

double nearest_rank(std::vector<double> values, double p, double if_empty) {
  if (values.empty()) return if_empty;
  std::sort(values.begin(), values.end());
  if (p <= 0.0) return values.front();
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size())));
  return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
}

double median(std::vector<double> values) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::string format_number(double v, int digits, std::string_view non_finite) {
  if (!std::isfinite(v)) return std::string(non_finite);
  std::ostringstream os;
  os.precision(digits);
  os << v;
  return os.str();
}

}  // namespace recede
