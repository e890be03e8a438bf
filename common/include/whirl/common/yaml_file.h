#pragma once
/// @file Opening a YAML file with errors that name it. For the readers of the project's files
/// (docs/file-formats.md) in every module; include it only in .cc files (it brings yaml-cpp).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace whirl {

/// The parsed document of `path` (a null node for an empty file). Throws std::invalid_argument
/// naming the file when it does not exist, is a folder, or is not valid YAML (with yaml-cpp's
/// line and column).
YAML::Node LoadYamlDocument(const std::filesystem::path& path);

/// Typed reads of one YAML file's fields, for every reader of the project's files: each error is
/// std::invalid_argument "<file>: field '<field>' <what>", so that a user is told which file and
/// which field, and every file's errors read alike.
class YamlFields {
 public:
  explicit YamlFields(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }

  [[noreturn]] void Fail(const std::string& field, const std::string& what) const;
  /// "<file>: unknown field '<field>'", with the expected names when given.
  [[noreturn]] void Unknown(const std::string& field, const std::string& expected = "") const;
  /// A finite number: "is '<text>', not a number" for another scalar, "must be a number" for a
  /// list or mapping, "is not finite".
  double Number(const YAML::Node& v, const std::string& field) const;
  /// A whole number within ±1e9: "must be an integer".
  int Integer(const YAML::Node& v, const std::string& field) const;
  /// A whole number in 0 .. 2^53 (seeds): "must be a whole number >= 0".
  std::uint64_t WholeNumber(const YAML::Node& v, const std::string& field) const;
  /// "must be true or false".
  bool Bool(const YAML::Node& v, const std::string& field) const;
  /// A non-empty scalar: "must be a non-empty string".
  std::string String(const YAML::Node& v, const std::string& field) const;
  /// A list of `n` numbers: "must be a list of n numbers", items named field[i].
  std::vector<double> Numbers(const YAML::Node& v, const std::string& field, int n) const;
  /// "must be a mapping".
  void RequireMap(const YAML::Node& v, const std::string& field) const;
  /// A mapping's key, which must be a name.
  std::string Key(const YAML::Node& key, const std::string& field) const;
  /// A file or folder name, relative to this file's folder unless absolute, lexically normal:
  /// "names '<text>': <path> not found" when it does not exist.
  std::filesystem::path ResolvePath(const YAML::Node& v, const std::string& field) const;

 private:
  std::string file_;
};

}  // namespace whirl
