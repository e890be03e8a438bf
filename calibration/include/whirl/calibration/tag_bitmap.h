#pragma once
/// @file A tag's printed pattern, from the apriltag library's own family tables: what a user prints
/// and glues on the gripper, and what the simulated camera draws.

#include <cstdint>
#include <vector>

#include "whirl/calibration/tag_detector.h"

namespace whirl::calibration {

/// A tag's printed bitmap: `total_cells` square (row-major, 0 or 255, row 0 at the top as the tag
/// is read); the detector's corners are those of the centred `border_cells` black square.
struct TagBitmap {
  int total_cells = 0;
  int border_cells = 0;
  std::vector<std::uint8_t> px;
};

/// Throws std::invalid_argument for an id outside the family.
TagBitmap MakeTagBitmap(TagFamily family, int id);

}  // namespace whirl::calibration
