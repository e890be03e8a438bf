#include "whirl/twin/scene.h"

#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "whirl/twin/collision_geometry.h"

namespace whirl::twin {
namespace {

// A kitchen-like cloud: a wall at x = -1 and a counter front at y = -1, 5 mm apart.
std::vector<Eigen::Vector3f> KitchenPoints() {
  std::vector<Eigen::Vector3f> pts;
  for (float a = -1.0f; a <= 1.0f; a += 0.005f) {
    for (float z = 0.0f; z <= 1.2f; z += 0.005f) {
      pts.emplace_back(-1.0f, a, z);
      pts.emplace_back(a, -1.0f, std::min(z, 0.9f));
    }
  }
  return pts;
}

TEST(SceneTest, DistanceFieldIsALowerBoundWithinTwoVoxels) {
  const Scene scene = Scene::FromPoints(KitchenPoints(), {});
  ASSERT_GT(scene.obstacles().size(), 1000u);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-0.9, 0.9);
  const double res = scene.options().resolution_m;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(U(rng), U(rng), 0.6 + 0.5 * U(rng));
    double truth = std::numeric_limits<double>::infinity();
    for (const auto& o : scene.obstacles()) truth = std::min(truth, (o - p).norm());
    const double bound = scene.DistanceLowerBound(p);
    // A bound, never above the truth; loose by at most the quantisation of query and obstacle
    // (two voxel diagonals) plus the voxel's own rounding (one more voxel edge).
    EXPECT_LE(bound, truth + 1e-9);
    EXPECT_GE(bound, std::min(truth, 0.5) - 2 * res * std::sqrt(3.0) - res);
  }
}

TEST(SceneTest, FloorAndCropAreRemoved) {
  std::vector<Eigen::Vector3f> pts = KitchenPoints();
  for (float x = -0.5f; x < 0.5f; x += 0.01f) pts.emplace_back(x, 0.3f, 0.005f);  // floor
  SceneOptions o;
  o.crop_B = Eigen::AlignedBox3d(Eigen::Vector3d(-2, -2, -1), Eigen::Vector3d(2, 0.5, 2));
  const Scene scene = Scene::FromPoints(pts, o);
  EXPECT_GE(scene.stats().floor_points, 100);
  for (const auto& p : scene.obstacles()) EXPECT_GE(p.z(), o.floor_height_m);
  EXPECT_GT(scene.stats().cropped_points, 0);  // the wall beyond y = 0.5
  for (const auto& p : scene.obstacles()) EXPECT_LE(p.y(), 0.5 + 1e-9);
}

TEST(SceneTest, NonFinitePointIsNamed) {
  std::vector<Eigen::Vector3f> pts = {{0, 0, 1}, {0, NAN, 1}};
  try {
    Scene::FromPoints(pts, {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("point 1"), std::string::npos);
  }
}

TEST(SceneTest, EmptySceneIsFree) {
  const Scene scene = Scene::FromPoints({}, {});
  EXPECT_TRUE(std::isinf(scene.DistanceLowerBound({0, 0, 0})));
  EXPECT_FALSE(scene.AnyObstacleNear({0, 0, 0}, 1.0, [](const Eigen::Vector3d&) { return true; }));
}

// Points on the surface of every collision shape of the Stretch at a posture, with D415-like
// noise, mixed with kitchen points: the self-filter must remove >= 99 % of the robot's points and
// <= 1 % of the others (issue 3).
TEST(SceneTest, SelfFilterRemovesTheRobot) {
  const RobotModel robot = RobotModel::LoadUrdf(
      std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf");
  Eigen::VectorXd q = robot.ZeroPositions();
  q[robot.joints()[robot.JointIndex("joint_lift")].q_index] = 0.7;
  q[robot.joints()[robot.JointIndex("joint_arm")].q_index] = 0.3;
  const auto X_BL = robot.ForwardKinematics(q);
  const auto geometry = PrepareRobotGeometry(robot);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<Eigen::Vector3f> robot_points;
  for (size_t l = 0; l < geometry.size(); ++l) {
    for (const ShapeGeometry& g : geometry[l]) {
      // Points on the surface: bisect the signed distance along random rays from the centre.
      for (int k = 0; k < 300; ++k) {
        const Eigen::Vector3d dir = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
        double inside = 0.0, outside = g.bounding_radius + 0.01;
        for (int it = 0; it < 30; ++it) {
          const double mid = 0.5 * (inside + outside);
          const Eigen::Vector3d p_L = g.centre_L + mid * dir;
          (g.SignedDistance(g.X_LS.inverse() * p_L) < 0 ? inside : outside) = mid;
        }
        const Eigen::Vector3d p_B =
            X_BL[l] * (g.centre_L + inside * dir) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        if (p_B.z() < SceneOptions{}.floor_height_m) continue;  // the floor band: not the self-filter's job
        robot_points.push_back(p_B.cast<float>());
      }
    }
  }
  ASSERT_GT(robot_points.size(), 1000u);
  const std::vector<Eigen::Vector3f> kitchen = KitchenPoints();
  const SceneOptions o;  // the counts are of points, whatever the voxel size
  std::vector<Eigen::Vector3f> all = kitchen;
  all.insert(all.end(), robot_points.begin(), robot_points.end());
  const Scene only_kitchen = Scene::FromPoints(kitchen, o, &robot, &q);
  const Scene mixed = Scene::FromPoints(all, o, &robot, &q);
  const int kitchen_removed = only_kitchen.stats().robot_points;
  const int robot_removed = mixed.stats().robot_points - kitchen_removed;
  EXPECT_GE(robot_removed, 0.99 * robot_points.size());
  EXPECT_LE(kitchen_removed, 0.01 * (kitchen.size() - only_kitchen.stats().floor_points));
}

}  // namespace
}  // namespace whirl::twin
