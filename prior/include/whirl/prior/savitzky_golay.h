#pragma once
/// @file Savitzky-Golay smoothing: the prior's contact signal c_t (docs/prior.md).

#include <vector>

namespace whirl::prior {

/// Savitzky-Golay smoothing (Savitzky and Golay 1964) of uniformly sampled values: each output is
/// the value at its sample of the least-squares polynomial of degree `order` fitted to the
/// `window` samples centred on it. Near the ends, where a centred window does not fit, the
/// polynomial fitted to the first (last) `window` samples is evaluated at each end sample
/// (scipy's savgol_filter mode "interp"), so polynomials of degree <= order are reproduced
/// exactly everywhere. A series shorter than the window is fitted as a whole, with the degree
/// lowered to size - 1 when needed. Throws std::invalid_argument unless `window` is odd and
/// positive and 0 <= order < window, or when a value is not finite.
std::vector<double> SavitzkyGolaySmooth(const std::vector<double>& values, int window, int order);

}  // namespace whirl::prior
