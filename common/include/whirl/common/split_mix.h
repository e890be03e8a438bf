#pragma once
/// @file The seed mixer of whirl's random streams (SplitMix64's finaliser, Steele, Lea and Flood
/// 2014), so that a draw is a function of (seed, stream, index): the simulations' noise and the
/// learner's DeriveSeed.

#include <cstdint>

namespace whirl {

inline std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace whirl
