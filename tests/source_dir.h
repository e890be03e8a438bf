#pragma once
// The source tree's folders, for tests that read the shipped assets (WHIRL_SOURCE_DIR is set by
// tests/CMakeLists.txt). Shared so that test files compiled in one unity batch do not define them
// twice.

#include <filesystem>

namespace whirl::testing {

inline const std::filesystem::path kSource{WHIRL_SOURCE_DIR};
inline const std::filesystem::path kTasks = kSource / "assets/tasks";

}  // namespace whirl::testing
