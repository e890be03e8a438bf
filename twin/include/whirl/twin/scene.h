#pragma once
/// @file The scene of the twin, from a point cloud in B: the robot's own points removed (a
/// self-filter against the robot model at its recorded joint state, with padding), the floor
/// removed (the robot stands on it; the screen's workspace box keeps the gripper above it), and
/// what remains kept as occupied voxels of the grid with edge `resolution_m` (default 2 cm) whose
/// cells are [k·res, (k+1)·res) on each axis of B. An obstacle is the box of the points the camera
/// measured in its voxel (within the voxel's cube): a distance to it never exceeds the distance to
/// any of those points. A distance field over the same grid gives fast lower bounds.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "whirl/calibration/point_cloud.h"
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

  /// Edge of the voxels (m); the grid's cells are [k·res, (k+1)·res) on each axis of B.
  double resolution_m() const { return options_.resolution_m; }
  /// The occupied voxels' integer grid indices k, each voxel once, sorted.
  const std::vector<Eigen::Vector3i>& voxels() const { return voxels_; }
  /// The obstacles, in voxels() order: the box (B, m) of the points measured in each voxel, and
  /// its centre. Each box lies within its voxel's cube; one point gives a box of no extent.
  const std::vector<Eigen::AlignedBox3d>& obstacle_boxes() const { return seen_; }
  const std::vector<Eigen::Vector3d>& obstacles() const { return centres_; }
  /// Voxel i's cube in B (the cell its obstacle box lies in).
  Eigen::AlignedBox3d VoxelBox(int i) const;
  const SceneStats& stats() const { return stats_; }
  const SceneOptions& options() const { return options_; }

  /// A lower bound (m) on the distance from p_B to the nearest obstacle voxel's cube, and so to
  /// every obstacle box (from the distance field; exact up to two voxel diagonals). +inf for an
  /// empty scene.
  double DistanceLowerBound(const Eigen::Vector3d& p_B) const;

  /// Calls f(i) with the index of every obstacle voxel whose cube meets the axis-aligned box of
  /// half edge `radius` around p_B (so every obstacle closer than `radius`, and some farther);
  /// stops early when f returns true, and then returns true.
  template <typename F>
  bool AnyObstacleNear(const Eigen::Vector3d& p_B, double radius, F&& f) const;

 private:
  SceneOptions options_;
  SceneStats stats_;
  std::vector<Eigen::Vector3i> voxels_;
  std::vector<Eigen::AlignedBox3d> seen_;
  std::vector<Eigen::Vector3d> centres_;
  // A dense grid of the same cells as the voxels, over their index box plus a margin: cell
  // (k - grid_lo_) holds the index + 1 of voxel k (0 = free), and a lower bound on the distance
  // from any point of the cell to any obstacle cube. Voxels are unique, so no cell holds two.
  Eigen::Vector3i grid_lo_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<int> occupancy_;
  std::vector<float> distance_m_;
  double margin_m_ = 0.0;

  void BuildGrid();
  Eigen::Vector3i VoxelOf(const Eigen::Vector3d& p_B) const;
  int Index(const Eigen::Vector3i& c) const { return (c.z() * dims_.y() + c.y()) * dims_.x() + c.x(); }
};

/// The header comment that records a scene file's voxel edge ("whirl_scene resolution_m R"), and
/// its reader: the resolution a file's comments declare, or none. Throws std::invalid_argument
/// naming `file` when such a comment is malformed or two disagree.
std::string SceneResolutionComment(double resolution_m);
std::optional<double> SceneResolutionFromComments(const std::vector<std::string>& comments,
                                                  const std::string& file);

/// The scene file's cloud (docs/file-formats.md, "The scene file"): each obstacle as the two
/// corners of the box of its points (one point when they coincide), in B, with the resolution
/// comment — voxelised again at that resolution, they give back the same boxes.
calibration::PointCloud SceneFileCloud(const Scene& scene);

template <typename F>
bool Scene::AnyObstacleNear(const Eigen::Vector3d& p_B, double radius, F&& f) const {
  if (voxels_.empty()) return false;
  // A cube k meets the box when k·res < p + radius and (k + 1)·res > p − radius, so
  // floor((p − radius) / res) <= k <= floor((p + radius) / res); widened by a micrometre against
  // rounding.
  const Eigen::Vector3d slack = Eigen::Vector3d::Constant(radius + 1e-6);
  const Eigen::Vector3i lo = VoxelOf(p_B - slack).cwiseMax(grid_lo_) - grid_lo_;
  const Eigen::Vector3i hi = VoxelOf(p_B + slack).cwiseMin(grid_lo_ + dims_ - Eigen::Vector3i::Ones()) - grid_lo_;
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const int o = occupancy_[Index({x, y, z})];
        if (o > 0 && f(o - 1)) return true;
      }
    }
  }
  return false;
}

}  // namespace whirl::twin
