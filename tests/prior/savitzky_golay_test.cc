#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "whirl/prior/prior.h"
#include "whirl/prior/savitzky_golay.h"

namespace whirl::prior {
namespace {

std::vector<double> Polynomial(int n, const std::vector<double>& coefficients) {
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) {
    const double x = 0.1 * i - 1.0;
    double power = 1.0;
    for (double c : coefficients) {
      v[i] += c * power;
      power *= x;
    }
  }
  return v;
}

// A least-squares fit reproduces any polynomial of degree <= order, including at the ends where
// the window is shifted; the error is rounding only. Values reach ~100 (x^4 at x = 2.9) and the
// fit's normal equations lose a few digits, so 1e-10 relative is ~1e6 ulp of margin.
TEST(SavitzkyGolayTest, ExactOnPolynomialsUpToItsOrder) {
  for (int order = 0; order <= 4; ++order) {
    for (int degree = 0; degree <= order; ++degree) {
      std::vector<double> c(degree + 1);
      for (int k = 0; k <= degree; ++k) c[k] = 0.7 - 0.3 * k + 0.05 * k * k;
      const auto x = Polynomial(40, c);
      for (int window : {order + 1 + (order % 2 == 0 ? 0 : 1), 9, 15}) {
        if (window <= order) continue;
        const auto y = SavitzkyGolaySmooth(x, window, order);
        ASSERT_EQ(y.size(), x.size());
        for (size_t i = 0; i < x.size(); ++i) {
          EXPECT_NEAR(y[i], x[i], 1e-10 * (1.0 + std::abs(x[i])))
              << "order " << order << " degree " << degree << " window " << window << " sample "
              << i;
        }
      }
    }
  }
}

TEST(SavitzkyGolayTest, MatchesTheTabulatedCoefficients) {
  // Savitzky and Golay's table for a quadratic over 9 points: (-21, 14, 39, 54, 59, 54, 39, 14,
  // -21) / 231. An impulse at the centre of a 9-sample series returns the centre coefficient.
  std::vector<double> impulse(9, 0.0);
  impulse[4] = 1.0;
  const auto y = SavitzkyGolaySmooth(impulse, 9, 2);
  EXPECT_NEAR(y[4], 59.0 / 231.0, 1e-14);
  std::vector<double> wide(21, 0.0);
  wide[10] = 1.0;
  const auto z = SavitzkyGolaySmooth(wide, 9, 2);
  const double table[] = {-21, 14, 39, 54, 59, 54, 39, 14, -21};
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(z[6 + k], table[8 - k] / 231.0, 1e-14) << k;
  EXPECT_NEAR(z[5], 0.0, 1e-14);
}

TEST(SavitzkyGolayTest, SmoothsNoise) {
  // White noise through the 9-point quadratic filter: in the interior the variance drops by the
  // sum of squared coefficients, 59/231 = 0.255 (std ratio 0.505). With 4000 samples the measured
  // ratio is within a few percent of that; 0.45 .. 0.56 leaves room for the seed.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x(4000);
  for (double& v : x) v = 3.0 + noise(rng);
  const auto y = SavitzkyGolaySmooth(x, 9, 2);
  double sx = 0, sy = 0;
  for (size_t i = 10; i + 10 < x.size(); ++i) {
    sx += (x[i] - 3.0) * (x[i] - 3.0);
    sy += (y[i] - 3.0) * (y[i] - 3.0);
  }
  const double ratio = std::sqrt(sy / sx);
  EXPECT_GT(ratio, 0.45);
  EXPECT_LT(ratio, 0.56);
}

TEST(SavitzkyGolayTest, KeepsAStepEdgeInPlace) {
  // Contact switching on at sample 20: the symmetric filter crosses 0.5 between 19 and 20.
  std::vector<double> step(40, 0.0);
  for (int i = 20; i < 40; ++i) step[i] = 1.0;
  const auto y = SavitzkyGolaySmooth(step, 9, 2);
  EXPECT_LT(y[19], 0.5);
  EXPECT_GT(y[20], 0.5);
  // Single-sample flicker inside a contact stays above 0.5.
  step[30] = 0.0;
  EXPECT_GT(SavitzkyGolaySmooth(step, 9, 2)[30], 0.5);
}

TEST(SavitzkyGolayTest, ShortSeriesAreFittedWhole) {
  // 4 samples with a window of 9: a quadratic through 4 points, exact on a quadratic.
  const auto x = Polynomial(4, {1.0, -2.0, 0.5});
  const auto y = SavitzkyGolaySmooth(x, 9, 2);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(y[i], x[i], 1e-12);
  // 2 samples with order 2: the degree drops to 1, a line through both.
  const auto z = SavitzkyGolaySmooth({1.0, 3.0}, 9, 2);
  EXPECT_NEAR(z[0], 1.0, 1e-12);
  EXPECT_NEAR(z[1], 3.0, 1e-12);
  EXPECT_TRUE(SavitzkyGolaySmooth({}, 9, 2).empty());
  EXPECT_NEAR(SavitzkyGolaySmooth({4.0}, 9, 2)[0], 4.0, 1e-12);
}

TEST(SavitzkyGolayTest, RejectsBadArguments) {
  const std::vector<double> x(20, 1.0);
  EXPECT_THROW(SavitzkyGolaySmooth(x, 8, 2), std::invalid_argument);
  EXPECT_THROW(SavitzkyGolaySmooth(x, 0, 0), std::invalid_argument);
  EXPECT_THROW(SavitzkyGolaySmooth(x, 5, 5), std::invalid_argument);
  EXPECT_THROW(SavitzkyGolaySmooth(x, 5, -1), std::invalid_argument);
  EXPECT_THROW(SavitzkyGolaySmooth({1.0, NAN, 2.0}, 3, 1), std::invalid_argument);
}

}  // namespace
}  // namespace whirl::prior
