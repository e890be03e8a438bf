#include "whirl/common/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace whirl {
namespace {

std::vector<double> SortedFinite(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

double Median(std::vector<double> values) {
  const std::vector<double> v = SortedFinite(std::move(values));
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Percentile(std::vector<double> values, double q) {
  const std::vector<double> v = SortedFinite(std::move(values));
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

}  // namespace whirl
