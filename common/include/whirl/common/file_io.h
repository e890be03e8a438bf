#pragma once
/// @file Writing files so that a crash never leaves half of one.

#include <filesystem>
#include <string>

namespace whirl {

/// Writes `text` to `path` through a temporary next to it (`path`.tmp) and a rename, creating the
/// parent folders: a reader sees the old file or the whole new one, never a part. Throws
/// std::runtime_error naming `path` when it cannot be opened, written or renamed.
void WriteTextFileAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace whirl
