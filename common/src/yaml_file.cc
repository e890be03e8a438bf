#include "whirl/common/yaml_file.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace whirl {

YAML::Node LoadYamlDocument(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::invalid_argument(path.string() + ": file not found");
  if (std::filesystem::is_directory(path, ec)) {
    throw std::invalid_argument(path.string() + ": is a folder, not a YAML file");
  }
  try {
    return YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(path.string() + ": invalid YAML: " + e.what());
  }
}

void YamlFields::Fail(const std::string& field, const std::string& what) const {
  throw std::invalid_argument(file_ + ": field '" + field + "' " + what);
}

void YamlFields::Unknown(const std::string& field, const std::string& expected) const {
  throw std::invalid_argument(file_ + ": unknown field '" + field + "'" +
                              (expected.empty() ? "" : " (expected: " + expected + ")"));
}

double YamlFields::Number(const YAML::Node& v, const std::string& field) const {
  if (!v.IsScalar()) Fail(field, "must be a number");
  double x = 0.0;
  try {
    x = v.as<double>();
  } catch (const YAML::Exception&) {
    Fail(field, "is '" + v.Scalar() + "', not a number");
  }
  if (!std::isfinite(x)) Fail(field, "is not finite");
  return x;
}

int YamlFields::Integer(const YAML::Node& v, const std::string& field) const {
  const double x = Number(v, field);
  if (x != std::floor(x) || std::abs(x) > 1e9) Fail(field, "must be an integer");
  return static_cast<int>(x);
}

std::uint64_t YamlFields::WholeNumber(const YAML::Node& v, const std::string& field) const {
  const double x = Number(v, field);
  if (x < 0 || x != std::floor(x) || x > 9007199254740992.0) Fail(field, "must be a whole number >= 0");
  return static_cast<std::uint64_t>(x);
}

bool YamlFields::Bool(const YAML::Node& v, const std::string& field) const {
  try {
    if (v.IsScalar()) return v.as<bool>();
  } catch (const YAML::Exception&) {
  }
  Fail(field, "must be true or false");
}

std::string YamlFields::String(const YAML::Node& v, const std::string& field) const {
  if (!v.IsScalar() || v.Scalar().empty()) Fail(field, "must be a non-empty string");
  return v.Scalar();
}

std::vector<double> YamlFields::Numbers(const YAML::Node& v, const std::string& field, int n) const {
  if (!v.IsSequence() || static_cast<int>(v.size()) != n) {
    Fail(field, "must be a list of " + std::to_string(n) + " numbers");
  }
  std::vector<double> out;
  for (int i = 0; i < n; ++i) out.push_back(Number(v[i], field + "[" + std::to_string(i) + "]"));
  return out;
}

void YamlFields::RequireMap(const YAML::Node& v, const std::string& field) const {
  if (!v.IsMap()) Fail(field, "must be a mapping");
}

std::string YamlFields::Key(const YAML::Node& key, const std::string& field) const {
  if (!key.IsScalar()) {
    throw std::invalid_argument(file_ + ": " + (field.empty() ? "a" : "field '" + field + "' has a") +
                                " key that is not a name");
  }
  return key.Scalar();
}

std::filesystem::path YamlFields::ResolvePath(const YAML::Node& v, const std::string& field) const {
  std::filesystem::path p = String(v, field);
  if (p.is_relative()) p = std::filesystem::path(file_).parent_path() / p;
  p = p.lexically_normal();
  std::error_code ec;
  if (!std::filesystem::exists(p, ec)) Fail(field, "names '" + v.Scalar() + "': " + p.string() + " not found");
  return p;
}

}  // namespace whirl
