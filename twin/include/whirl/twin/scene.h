#pragma once
/// @file The scene of the twin, from a point cloud in B: the robot's own points removed (a
/// self-filter against the robot model at its recorded joint state, with padding), the floor
/// removed (the robot stands on it; the screen's workspace box keeps the gripper above it), and
/// what remains kept as obstacles at a fixed resolution (default 2 cm) with a distance field for
/// fast clearance queries.

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "whirl/twin/robot_model.h"

namespace whirl::twin {

struct SceneOptions {
  /// Edge of an obstacle voxel (m).
  double resolution_m = 0.02;
  /// Points below this height are the floor (m): 3σ of D415 depth noise at 2.5 m (1.5 cm).
  double floor_height_m = 0.05;
  /// Padding of the robot's shapes when removing its own points (m).
  double self_filter_padding_m = 0.03;
  /// Voxels with fewer points are dropped as noise (flying pixels).
  int min_points_per_voxel = 1;
  /// Only points inside this box are kept (B); none: everything.
  std::optional<Eigen::AlignedBox3d> crop_B;

  bool IsValid(std::string* why) const;
};

struct SceneStats {
  int input_points = 0;
  int robot_points = 0;
  int floor_points = 0;
  int cropped_points = 0;
  int obstacle_voxels = 0;
};

class Scene {
 public:
  /// Builds the scene. With a robot model and its joint state, points within the padded robot
  /// shapes are removed first. Throws std::invalid_argument on non-finite points.
  static Scene FromPoints(const std::vector<Eigen::Vector3f>& points_B, const SceneOptions& options,
                          const RobotModel* robot = nullptr, const Eigen::VectorXd* q = nullptr);

  /// Obstacle voxel centres (B, m).
  const std::vector<Eigen::Vector3d>& obstacles() const { return obstacles_; }
  const SceneStats& stats() const { return stats_; }
  const SceneOptions& options() const { return options_; }

  /// A lower bound (m) on the distance from p_B to the nearest obstacle voxel centre (from the
  /// distance field; exact up to one voxel). Large outside the field's box.
  double DistanceLowerBound(const Eigen::Vector3d& p_B) const;

  /// Calls f(p_obstacle_B) for every obstacle within `radius` of p_B (and some slightly beyond);
  /// stops early when f returns true, and then returns true.
  template <typename F>
  bool AnyObstacleNear(const Eigen::Vector3d& p_B, double radius, F&& f) const;

 private:
  SceneOptions options_;
  SceneStats stats_;
  std::vector<Eigen::Vector3d> obstacles_;
  // Dense grid over the obstacles' box plus a margin: obstacle index + 1 (0 = free), and the
  // squared Euclidean distance in voxels to the nearest obstacle.
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<int> occupancy_;
  std::vector<float> distance_m_;
  double margin_m_ = 0.0;

  bool Cell(const Eigen::Vector3d& p, Eigen::Vector3i* c) const;
  int Index(const Eigen::Vector3i& c) const { return (c.z() * dims_.y() + c.y()) * dims_.x() + c.x(); }
};

template <typename F>
bool Scene::AnyObstacleNear(const Eigen::Vector3d& p_B, double radius, F&& f) const {
  if (dims_.minCoeff() <= 0) return false;
  const double res = options_.resolution_m;
  Eigen::Vector3i lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(0, static_cast<int>(std::floor((p_B[a] - radius - origin_[a]) / res)));
    hi[a] = std::min(dims_[a] - 1, static_cast<int>(std::floor((p_B[a] + radius - origin_[a]) / res)));
  }
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const int o = occupancy_[Index({x, y, z})];
        if (o > 0 && f(obstacles_[o - 1])) return true;
      }
    }
  }
  return false;
}

}  // namespace whirl::twin
