#include "whirl/twin/scene.h"

#include <array>
#include <filesystem>
#include <random>
#include <set>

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
  const double res = scene.resolution_m();
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(U(rng), U(rng), 0.6 + 0.5 * U(rng));
    double truth = std::numeric_limits<double>::infinity();
    for (int k = 0; k < static_cast<int>(scene.voxels().size()); ++k) {
      truth = std::min(truth, scene.VoxelBox(k).exteriorDistance(p));
    }
    const double bound = scene.DistanceLowerBound(p);
    // A bound on the distance to the nearest cube (so to every obstacle box in one), never above
    // it; loose by at most the
    // quantisation of the query and the obstacle (two half diagonals) plus a voxel edge (the
    // nearest cube by centre is not always the nearest by face).
    EXPECT_LE(bound, truth + 1e-9);
    EXPECT_GE(bound, std::min(truth, 0.5) - res * std::sqrt(3.0) - res);
  }
}

// Issue 16: the lookup grid was not aligned with the voxels, so two obstacles could share a cell
// and the later one overwrote the earlier. Every occupied voxel, computed here from the points,
// must be an obstacle and be found by a lookup at its own centre, wherever the cloud lies.
TEST(SceneTest, NoObstacleIsLostOrMerged) {
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> U(-1, 1);
  for (const double res : {0.01, 0.02, 0.035, 0.05}) {
    for (int trial = 0; trial < 25; ++trial) {
      const Eigen::Vector3d offset(U(rng) * 3, U(rng) * 3, 1.0 + U(rng) * 0.5);
      std::vector<Eigen::Vector3f> pts;
      std::set<std::array<int, 3>> truth;
      const int n = 1 + static_cast<int>((U(rng) + 1) * 200);
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d p = offset + 0.2 * Eigen::Vector3d(U(rng), U(rng), U(rng));
        pts.push_back(p.cast<float>());
        const Eigen::Vector3d q = pts.back().cast<double>();
        truth.insert({static_cast<int>(std::floor(q.x() / res)), static_cast<int>(std::floor(q.y() / res)),
                      static_cast<int>(std::floor(q.z() / res))});
      }
      SceneOptions o;
      o.resolution_m = res;
      const Scene scene = Scene::FromPoints(pts, o);
      ASSERT_EQ(scene.voxels().size(), truth.size()) << "res " << res << " trial " << trial;
      for (int i = 0; i < static_cast<int>(scene.voxels().size()); ++i) {
        const Eigen::Vector3i& k = scene.voxels()[i];
        EXPECT_TRUE(truth.count({k.x(), k.y(), k.z()}));
        EXPECT_TRUE(scene.VoxelBox(i).contains(scene.obstacles()[i]));
        int found = 0;
        scene.AnyObstacleNear(scene.obstacles()[i], 0.0, [&](int j) {
          found += j == i;
          return false;
        });
        EXPECT_EQ(found, 1) << "voxel " << k.transpose() << " at res " << res;
        EXPECT_EQ(scene.DistanceLowerBound(scene.obstacles()[i]), 0.0);
      }
    }
  }
}

// The reproduction of issue 16 at library level: an obstacle 2.5 cm from another does not hide it.
TEST(SceneTest, AnObstacleNextToAnotherIsKept) {
  const Scene a = Scene::FromPoints({{-0.283f, -1.084f, 1.089f}, {0.019f, -0.484f, 0.7894f}}, {});
  const Scene b = Scene::FromPoints(
      {{-0.283f, -1.084f, 1.089f}, {0.019f, -0.484f, 0.7894f}, {0.034f, -0.484f, 0.7894f}}, {});
  ASSERT_EQ(a.voxels().size(), 2u);
  ASSERT_EQ(b.voxels().size(), 3u);
  auto near = [](const Scene& s) {
    std::vector<Eigen::Vector3d> out;
    s.AnyObstacleNear({0.0, -0.484, 0.7894}, 0.03, [&](int i) {
      out.push_back(s.obstacles()[i]);
      return false;
    });
    return out;
  };
  EXPECT_EQ(near(a).size(), 1u);
  EXPECT_EQ(near(b).size(), 2u);
}

// An obstacle is the box of the points in its voxel, inside the voxel's cube; the box's two
// corners, voxelised again (as `whirl scene` writes them and `whirl dry-run` reads them), give
// back the same boxes.
TEST(SceneTest, ObstaclesAreTheBoxesOfWhatWasSeen) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(0.3 * U(rng), 0.3 * U(rng), 1 + 0.3 * U(rng));
  const Scene scene = Scene::FromPoints(pts, {});
  const double res = scene.resolution_m();
  std::vector<Eigen::AlignedBox3d> truth(scene.voxels().size());
  for (const auto& p : pts) {
    const Eigen::Vector3i k = (p.cast<double>() / res).array().floor().cast<int>();
    const auto it = std::lower_bound(scene.voxels().begin(), scene.voxels().end(), k, [](const auto& a, const auto& b) {
      return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
    });
    ASSERT_TRUE(it != scene.voxels().end() && *it == k);
    truth[it - scene.voxels().begin()].extend(p.cast<double>());
  }
  std::vector<Eigen::Vector3f> corners;
  for (size_t i = 0; i < truth.size(); ++i) {
    const Eigen::AlignedBox3d& box = scene.obstacle_boxes()[i];
    EXPECT_TRUE(box.isApprox(truth[i])) << i;
    EXPECT_TRUE(scene.VoxelBox(static_cast<int>(i)).contains(box)) << i;
    corners.push_back(box.min().cast<float>());
    corners.push_back(box.max().cast<float>());
  }
  const Scene again = Scene::FromPoints(corners, {});
  ASSERT_EQ(again.voxels(), scene.voxels());
  for (size_t i = 0; i < truth.size(); ++i) EXPECT_TRUE(again.obstacle_boxes()[i].isApprox(scene.obstacle_boxes()[i]));
}

// Adding points only ever adds voxels.
TEST(SceneTest, AddingPointsNeverRemovesAnObstacle) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < 100; ++i) pts.emplace_back(U(rng), U(rng), 1 + U(rng) * 0.5);
    const Scene before = Scene::FromPoints(pts, {});
    for (int i = 0; i < 100; ++i) pts.emplace_back(U(rng), U(rng), 1 + U(rng) * 0.5);
    const Scene after = Scene::FromPoints(pts, {});
    const std::set<std::array<int, 3>> kept = [&] {
      std::set<std::array<int, 3>> s;
      for (const auto& k : after.voxels()) s.insert({k.x(), k.y(), k.z()});
      return s;
    }();
    for (const auto& k : before.voxels()) EXPECT_TRUE(kept.count({k.x(), k.y(), k.z()}));
  }
}

TEST(SceneTest, ResolutionCommentRoundTrips) {
  const std::string c = SceneResolutionComment(0.035);
  EXPECT_EQ(SceneResolutionFromComments({"PCL generated", c}, "s.pcd"), 0.035);
  EXPECT_FALSE(SceneResolutionFromComments({"PCL generated"}, "s.pcd"));
  for (const std::string bad : {"whirl_scene resolution_m", "whirl_scene resolution_m -1",
                                "whirl_scene voxel 0.02", "whirl_scene resolution_m 0.02 m"}) {
    try {
      SceneResolutionFromComments({bad}, "s.pcd");
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("s.pcd"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(SceneResolutionFromComments({c, SceneResolutionComment(0.02)}, "s.pcd"), std::invalid_argument);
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
  EXPECT_FALSE(scene.AnyObstacleNear({0, 0, 0}, 1.0, [](int) { return true; }));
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
