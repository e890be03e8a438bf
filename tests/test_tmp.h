#pragma once
// Scratch paths for tests: unique per process and test, because ctest runs tests in parallel and
// several test runs may share a machine's temporary folder.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

namespace whirl::testing {

inline std::filesystem::path UniqueTempPath(const std::string& stem) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string test = info != nullptr ? info->name() : "none";
  // A parameterised test's name holds a '/' ("Solve/0"), which would make the path a folder
  // inside a folder that removing the path leaves behind.
  for (char& c : test) {
    if (c == '/') c = '_';
  }
  return std::filesystem::temp_directory_path() /
         (stem + "_" + std::to_string(::getpid()) + "_" + test);
}

}  // namespace whirl::testing
