#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "test_tmp.h"

#include "whirl/calibration/point_cloud.h"

namespace whirl::calibration {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

PointCloud RandomCloud(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> U(-3.0f, 3.0f);
  PointCloud cloud;
  for (std::size_t i = 0; i < n; ++i) cloud.points.emplace_back(U(rng), U(rng), U(rng));
  cloud.width = static_cast<int>(n);
  cloud.height = 1;
  return cloud;
}

PointCloud OrganizedCloud() {
  PointCloud cloud = RandomCloud(6 * 4, 3);
  cloud.width = 6;
  cloud.height = 4;
  cloud.points[0].setConstant(kNaN);
  cloud.points[13].setConstant(kNaN);
  cloud.frame = "C";
  return cloud;
}

class PointCloudIoTest : public ::testing::Test {
 protected:
  // One folder per test: ctest runs the tests of this fixture in parallel.
  std::filesystem::path dir_ = whirl::testing::UniqueTempPath("whirl_point_cloud_test");
  void SetUp() override {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path Write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  static std::string LoadError(const std::filesystem::path& p) {
    try {
      LoadPointCloud(p);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
  static std::string SaveError(const PointCloud& cloud, const std::filesystem::path& p) {
    try {
      SavePointCloud(cloud, p);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
  static std::string AsciiPcd(int width, int height, const std::string& data,
                              const std::string& fields = "x y z") {
    const int n = width * height;
    std::string size = "4", type = "F", count = "1";
    for (std::size_t i = 1; i < fields.size(); ++i) {
      if (fields[i] == ' ') size += " 4", type += " F", count += " 1";
    }
    return "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type +
           "\nCOUNT " + count + "\nWIDTH " + std::to_string(width) + "\nHEIGHT " +
           std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
           "\nDATA ascii\n" + data;
  }
};

TEST_F(PointCloudIoTest, RoundTripsExactly) {
  const PointCloud cloud = RandomCloud(1000, 1);
  for (const char* name : {"scene.pcd", "scene.ply", "upper.PCD", "sub/dir/scene.ply"}) {
    const auto path = dir_ / name;
    SavePointCloud(cloud, path);
    EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp")) << name;
    const PointCloud back = LoadPointCloud(path);
    // Binary float32 files: bit-exact.
    EXPECT_EQ(back.points, cloud.points) << name;
    EXPECT_EQ(back.width, 1000) << name;
    EXPECT_EQ(back.height, 1) << name;
    EXPECT_EQ(back.frame, "B") << name;
  }
  EXPECT_EQ(LoadPointCloud(dir_ / "scene.pcd", "C").frame, "C");
  // Overwriting replaces the file.
  const PointCloud other = RandomCloud(10, 2);
  SavePointCloud(other, dir_ / "scene.pcd");
  EXPECT_EQ(LoadPointCloud(dir_ / "scene.pcd").points, other.points);
}

// Header comments (a scene's voxel edge) survive a save and a load, binary data intact, and
// other programs' comments are read too.
TEST_F(PointCloudIoTest, CommentsRoundTrip) {
  PointCloud cloud = RandomCloud(500, 4);
  cloud.comments = {"whirl_scene resolution_m 0.02", "made by a test"};
  for (const char* name : {"c.pcd", "c.ply"}) {
    SavePointCloud(cloud, dir_ / name);
    const PointCloud back = LoadPointCloud(dir_ / name);
    EXPECT_EQ(back.points, cloud.points) << name;
    EXPECT_EQ(back.comments, cloud.comments) << name;
  }
  EXPECT_TRUE(LoadPointCloud(dir_ / "c.pcd").comments.size() == 2);
  const auto ascii = Write("other.pcd", "# .PCD v0.7\n# from elsewhere\n" + AsciiPcd(1, 1, "0 0 1\n").substr(12));
  EXPECT_EQ(LoadPointCloud(ascii).comments, std::vector<std::string>{"from elsewhere"});
  const PointCloud plain = RandomCloud(3, 5);
  SavePointCloud(plain, dir_ / "plain.ply");
  EXPECT_TRUE(LoadPointCloud(dir_ / "plain.ply").comments.empty());
  cloud.comments = {"two\nlines"};
  EXPECT_THROW(SavePointCloud(cloud, dir_ / "bad.pcd"), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "bad.pcd.tmp"));
}

TEST_F(PointCloudIoTest, OrganizedKeepsGridAndNaN) {
  const PointCloud cloud = OrganizedCloud();
  for (const char* name : {"organized.pcd", "organized.ply"}) {
    SavePointCloud(cloud, dir_ / name);
    const PointCloud back = LoadPointCloud(dir_ / name, "C");
    EXPECT_EQ(back.width, 6);
    EXPECT_EQ(back.height, 4);
    ASSERT_EQ(back.size(), cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (i == 0 || i == 13) {
        EXPECT_TRUE(back.points[i].array().isNaN().all()) << i;
      } else {
        EXPECT_EQ(back.points[i], cloud.points[i]) << i;
      }
    }
  }
}

TEST_F(PointCloudIoTest, LoadErrorsNameTheFile) {
  const std::string missing = LoadError(dir_ / "missing.pcd");
  EXPECT_NE(missing.find("missing.pcd: file not found"), std::string::npos) << missing;

  SavePointCloud(RandomCloud(5, 4), dir_ / "scene.pcd");
  std::filesystem::copy_file(dir_ / "scene.pcd", dir_ / "scene.xyz");
  const std::string ext = LoadError(dir_ / "scene.xyz");
  EXPECT_NE(ext.find("scene.xyz: unknown point cloud extension '.xyz'"), std::string::npos) << ext;

  const std::string none = LoadError(Write("none.pcd", AsciiPcd(0, 1, "")));
  EXPECT_NE(none.find("none.pcd"), std::string::npos) << none;
  EXPECT_NE(none.find("no points"), std::string::npos) << none;

  const std::string nan =
      LoadError(Write("nan.pcd", AsciiPcd(4, 1, "0 0 0\n1 nan 1\n2 2 2\nnan nan nan\n")));
  EXPECT_NE(nan.find("nan.pcd: 2 of 4 points are not finite (the first at index 1)"),
            std::string::npos)
      << nan;

  const std::string inf = LoadError(Write("inf.pcd", AsciiPcd(2, 2,
                                                              "0 0 0\nnan nan nan\n1 1 1\n"
                                                              "inf 0 0\n")));
  EXPECT_NE(inf.find("inf.pcd: 1 of 4 points are infinite (the first at index 3)"),
            std::string::npos)
      << inf;

  const std::string all_nan = LoadError(Write("all_nan.pcd", AsciiPcd(1, 2,
                                                                      "nan nan nan\n"
                                                                      "nan nan nan\n")));
  EXPECT_NE(all_nan.find("all_nan.pcd: the organized cloud has no finite points"),
            std::string::npos)
      << all_nan;

  const std::string no_z = LoadError(Write("no_z.pcd", AsciiPcd(1, 1, "0 0\n", "x y")));
  EXPECT_NE(no_z.find("no_z.pcd: the cloud has no field 'z'"), std::string::npos) << no_z;

  const std::string garbage = LoadError(Write("garbage.ply", "this is not a PLY file\n"));
  EXPECT_NE(garbage.find("garbage.ply: cannot read as PLY"), std::string::npos) << garbage;

  std::filesystem::create_directories(dir_ / "folder.pcd");
  EXPECT_NE(LoadError(dir_ / "folder.pcd").find("not a regular file"), std::string::npos);
}

TEST_F(PointCloudIoTest, SaveErrorsNameTheFile) {
  const std::string ext = SaveError(RandomCloud(5, 5), dir_ / "scene.obj");
  EXPECT_NE(ext.find("scene.obj: unknown point cloud extension '.obj'"), std::string::npos) << ext;
  const std::string empty = SaveError(PointCloud{}, dir_ / "empty.pcd");
  EXPECT_NE(empty.find("empty.pcd: cannot save a cloud with no points"), std::string::npos)
      << empty;
  PointCloud nan = RandomCloud(5, 6);
  nan.points[2].x() = kNaN;
  const std::string bad = SaveError(nan, dir_ / "nan.ply");
  EXPECT_NE(bad.find("nan.ply: cannot save the cloud: point 2 is NaN in an unorganized cloud"),
            std::string::npos)
      << bad;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "nan.ply"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "empty.pcd"));
}

TEST(PointCloudTest, IsValidChecksTheLayout) {
  std::string why;
  PointCloud cloud = RandomCloud(4, 7);
  EXPECT_TRUE(cloud.IsValid(&why)) << why;
  EXPECT_FALSE(cloud.is_organized());
  cloud.width = 3;
  EXPECT_FALSE(cloud.IsValid(&why));
  EXPECT_NE(why.find("3 x 1"), std::string::npos) << why;
  cloud.width = 2;
  cloud.height = 2;
  cloud.points[1].setConstant(kNaN);
  EXPECT_TRUE(cloud.is_organized());
  EXPECT_TRUE(cloud.IsValid(&why)) << why;
  cloud.points[2].y() = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(cloud.IsValid(&why));
  EXPECT_NE(why.find("point 2 is infinite"), std::string::npos) << why;
  cloud = RandomCloud(2, 8);
  cloud.frame = "";
  EXPECT_FALSE(cloud.IsValid(nullptr));
}

TEST(PointCloudTest, CropToBox) {
  const Eigen::AlignedBox3f box(Eigen::Vector3f(-1, -1, -1), Eigen::Vector3f(1, 2, 1));
  const PointCloud cloud = RandomCloud(2000, 9);
  const PointCloud cropped = CropToBox(cloud, box);
  EXPECT_EQ(cropped.width, static_cast<int>(cropped.size()));
  EXPECT_EQ(cropped.frame, cloud.frame);
  std::size_t inside = 0;
  for (const auto& p : cloud.points) inside += box.contains(p) ? 1 : 0;
  EXPECT_EQ(cropped.size(), inside);
  for (const auto& p : cropped.points) EXPECT_TRUE(box.contains(p));

  const PointCloud organized = OrganizedCloud();
  const PointCloud cropped_organized = CropToBox(organized, box);
  EXPECT_EQ(cropped_organized.width, 6);
  EXPECT_EQ(cropped_organized.height, 4);
  ASSERT_EQ(cropped_organized.size(), organized.size());
  for (std::size_t i = 0; i < organized.size(); ++i) {
    if (box.contains(organized.points[i])) {
      EXPECT_EQ(cropped_organized.points[i], organized.points[i]);
    } else {
      EXPECT_TRUE(cropped_organized.points[i].array().isNaN().all());
    }
  }
}

}  // namespace
}  // namespace whirl::calibration
