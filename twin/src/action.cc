#include "whirl/twin/action.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace whirl::twin {

Psi Psi::FromVector(const std::vector<double>& numbers, const std::string& where) {
  if (numbers.size() != kPsiSize) {
    throw std::invalid_argument(where + ": psi must have " + std::to_string(kPsiSize) +
                                " numbers, got " + std::to_string(numbers.size()));
  }
  Psi psi;
  for (int i = 0; i < kPsiSize; ++i) {
    if (!std::isfinite(numbers[i])) {
      throw std::invalid_argument(where + ": psi[" + std::to_string(i) + "] is not finite");
    }
    psi.v[i] = numbers[i];
  }
  return psi;
}

Psi Psi::operator+(const Psi& delta) const {
  Psi out;
  for (int i = 0; i < kPsiSize; ++i) out.v[i] = v[i] + delta.v[i];
  return out;
}

std::array<double, kPsiSize> DefaultPsiScale() {
  return {0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.3, 0.3, 0.3, 0.5};
}

}  // namespace whirl::twin
