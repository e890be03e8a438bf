#include "whirl/twin/action.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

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

Psi Psi::FromJson(const nlohmann::json& list, const std::string& where) {
  if (!list.is_array()) {
    throw std::invalid_argument(where + ": psi must be a list of " + std::to_string(kPsiSize) +
                                " numbers");
  }
  std::vector<double> numbers;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_number()) {
      throw std::invalid_argument(where + ": psi[" + std::to_string(i) + "] is not a number");
    }
    numbers.push_back(list[i].get<double>());
  }
  return FromVector(numbers, where);
}

Psi Psi::PlusScaled(const PsiArray& residual, const PsiArray& scale) const {
  Psi out = *this;
  for (int i = 0; i < kPsiSize; ++i) out.v[i] += residual[i] * scale[i];
  return out;
}

Psi Psi::operator+(const Psi& delta) const {
  Psi out;
  for (int i = 0; i < kPsiSize; ++i) out.v[i] = v[i] + delta.v[i];
  return out;
}

PsiArray DefaultPsiScale() {
  return {0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.3, 0.3, 0.3, 0.5};
}

}  // namespace whirl::twin
