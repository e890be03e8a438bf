#pragma once
/// @file Small statistics of lists of numbers, for reports and robust thresholds.

#include <vector>

namespace whirl {

/// The median of the finite values (the mean of the two middle ones for an even count); NaN when
/// there are none.
double Median(std::vector<double> values);

/// The q-quantile (q in [0, 1]) of the finite values, as the value of nearest rank
/// round(q · (n − 1)) in sorted order; NaN when there are none.
double Percentile(std::vector<double> values, double q);

}  // namespace whirl
