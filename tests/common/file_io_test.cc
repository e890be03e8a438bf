#include "whirl/common/file_io.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "test_tmp.h"

namespace whirl {
namespace {

namespace fs = std::filesystem;

TEST(WriteFolderWhole, AFolderWrittenWholeAppearsWithEverything) {
  const fs::path dir = testing::UniqueTempPath("whole");
  fs::remove_all(dir);
  WriteFolderWhole(dir, [](const fs::path& staging) {
    WriteTextFileAtomically(staging / "a.txt", "a");
    WriteBinaryFileAtomically(staging / "sub" / "b.bin", std::string("\0\1", 2));
  });
  EXPECT_TRUE(fs::exists(dir / "a.txt"));
  EXPECT_EQ(fs::file_size(dir / "sub" / "b.bin"), 2u);
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
  fs::remove_all(dir);
}

TEST(WriteFolderWhole, AFailureLeavesNothingAndIsRethrown) {
  const fs::path dir = testing::UniqueTempPath("failed");
  fs::remove_all(dir);
  EXPECT_THROW(WriteFolderWhole(dir,
                                [](const fs::path& staging) {
                                  WriteTextFileAtomically(staging / "half.txt", "half");
                                  throw std::runtime_error("the robot stopped");
                                }),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
}

TEST(WriteFolderWhole, AnExistingFolderIsNeverOverwritten) {
  const fs::path dir = testing::UniqueTempPath("exists");
  fs::create_directories(dir);
  WriteTextFileAtomically(dir / "kept.txt", "kept");
  EXPECT_THROW(WriteFolderWhole(dir, [](const fs::path&) {}), std::invalid_argument);
  std::ifstream in(dir / "kept.txt");
  std::string text;
  in >> text;
  EXPECT_EQ(text, "kept");
  fs::remove_all(dir);
}

TEST(ReadTextFile, GivesBackWhatWasWrittenAndNamesAFileItCannotRead) {
  const fs::path dir = whirl::testing::UniqueTempPath("read_text_file");
  fs::remove_all(dir);
  const std::string bytes = std::string("line 1\nline 2\r\n") + '\0' + "after a zero byte";
  WriteTextFileAtomically(dir / "f.txt", bytes);
  EXPECT_EQ(ReadTextFile(dir / "f.txt"), bytes);
  try {
    ReadTextFile(dir / "missing.txt");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "missing.txt").string() + ": cannot be read");
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace whirl
