#include "whirl/link/keys.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "test_tmp.h"

namespace whirl::link {
namespace {

namespace fs = std::filesystem;

TEST(KeysTest, KeygenWritesPairsThatReadBackAndNeverOverwrites) {
  const fs::path dir = testing::UniqueTempPath("keys");
  fs::remove_all(dir);
  MakeKeysFolder(dir);
  const CurveKeyPair robot = ReadCertificate(dir / "robot.key_secret", true);
  const CurveKeyPair learner = ReadCertificate(dir / "learner.key_secret", true);
  EXPECT_EQ(robot.public_z85.size(), 40u);
  EXPECT_EQ(robot.secret_z85.size(), 40u);
  EXPECT_NE(robot.public_z85, learner.public_z85);
  EXPECT_EQ(ReadCertificate(dir / "robot.key", false).public_z85, robot.public_z85);
  // The robot lists the learner's key, and only it.
  EXPECT_EQ(ReadAuthorizedKeys(dir / "authorized_clients"), std::vector<std::string>{learner.public_z85});
  // Secret certificates are the owner's alone.
  const fs::perms p = fs::status(dir / "learner.key_secret").permissions();
  EXPECT_EQ(p & (fs::perms::group_all | fs::perms::others_all), fs::perms::none);
  EXPECT_THROW(MakeKeysFolder(dir), std::invalid_argument);
  EXPECT_EQ(ReadCertificate(dir / "robot.key_secret", true).secret_z85, robot.secret_z85);
  fs::remove_all(dir);
}

TEST(KeysTest, BadCertificatesAreNamed) {
  const fs::path dir = testing::UniqueTempPath("badkeys");
  fs::remove_all(dir);
  fs::create_directories(dir / "authorized_clients");
  std::ofstream(dir / "short.key") << "metadata\ncurve\n    public-key = \"tooshort\"\n";
  try {
    ReadCertificate(dir / "short.key", false);
    FAIL() << "a short key was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("short.key: no valid public-key"), std::string::npos) << e.what();
  }
  MakeKeysFolder(dir / "k");
  // A public certificate is not a secret one.
  EXPECT_THROW(ReadCertificate(dir / "k" / "robot.key", true), std::invalid_argument);
  EXPECT_THROW(ReadCertificate(dir / "missing.key", false), std::invalid_argument);
  // An empty list would let no one command the robot: refused, naming the folder.
  try {
    ReadAuthorizedKeys(dir / "authorized_clients");
    FAIL() << "an empty key list was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("holds no client key"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace whirl::link
