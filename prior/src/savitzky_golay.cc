#include "whirl/prior/savitzky_golay.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace whirl::prior {

std::vector<double> SavitzkyGolaySmooth(const std::vector<double>& values, int window, int order) {
  if (window < 1 || window % 2 == 0) {
    throw std::invalid_argument("Savitzky-Golay: window = " + std::to_string(window) +
                                " must be odd and positive");
  }
  if (order < 0 || order >= window) {
    throw std::invalid_argument("Savitzky-Golay: order = " + std::to_string(order) +
                                " must be in [0, window - 1] (window " + std::to_string(window) +
                                ")");
  }
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw std::invalid_argument("Savitzky-Golay: value " + std::to_string(i) + " is not finite");
    }
  }
  const int n = static_cast<int>(values.size());
  if (n == 0) return {};
  const int w = std::min(window, n);
  const int p = std::min(order, w - 1);
  // Vandermonde matrix of the window's sample positions, centred and scaled to [-1, 1] so that its
  // columns stay well conditioned; the fit's hat matrix H = Q Q^T (thin QR) maps the window's
  // samples to the fitted polynomial's values at them.
  const double centre = 0.5 * (w - 1);
  const double scale = std::max(centre, 1.0);
  Eigen::MatrixXd A(w, p + 1);
  for (int i = 0; i < w; ++i) {
    const double s = (i - centre) / scale;
    double power = 1.0;
    for (int k = 0; k <= p; ++k, power *= s) A(i, k) = power;
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(w, p + 1);
  const Eigen::MatrixXd H = Q * Q.transpose();
  const Eigen::Map<const Eigen::VectorXd> x(values.data(), n);
  const int half = (w - 1) / 2;
  std::vector<double> out(n);
  for (int i = 0; i < n; ++i) {
    // The centred window where it fits; at the ends the first or last full window.
    const int start = std::clamp(i - half, 0, n - w);
    out[i] = H.row(i - start).dot(x.segment(start, w));
  }
  return out;
}

}  // namespace whirl::prior
