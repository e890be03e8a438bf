#pragma once
/// @file Reading a whole file, and writing files so that a crash never leaves half of one.

#include <filesystem>
#include <functional>
#include <string>

namespace whirl {

/// The whole of `path`'s bytes. Throws std::invalid_argument naming `path` when it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);

/// Writes `text` to `path` through a temporary next to it (`path`.tmp) and a rename, creating the
/// parent folders: a reader sees the old file or the whole new one, never a part. Throws
/// std::runtime_error naming `path` when it cannot be opened, written or renamed.
void WriteTextFileAtomically(const std::filesystem::path& path, const std::string& text);

/// Writes binary `bytes` to `path` the same way.
void WriteBinaryFileAtomically(const std::filesystem::path& path, const std::string& bytes);

/// A folder written whole or not at all: `write(staging)` fills a new folder beside `folder`
/// (`folder`.partial), which is renamed to `folder` when `write` returns and removed when it
/// throws (the exception is rethrown). Throws std::invalid_argument when `folder` exists, and
/// std::runtime_error when the staging folder cannot be made, or renamed (it is then kept, complete).
void WriteFolderWhole(const std::filesystem::path& folder,
                      const std::function<void(const std::filesystem::path&)>& write);

}  // namespace whirl
