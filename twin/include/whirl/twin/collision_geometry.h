#pragma once
/// @file Point-to-shape distances for the robot's collision shapes, used by the self-filter and
/// the screen. Distances are Euclidean for boxes, cylinders and spheres; for convex hulls the
/// largest plane distance, which never exceeds the true distance outside the hull (a safe bound).

#include <vector>

#include <Eigen/Core>

#include "whirl/twin/robot_model.h"

namespace whirl::twin {

/// A collision shape prepared for distance queries: hull planes computed, bounding sphere known.
struct ShapeGeometry {
  CollisionShape::Kind kind = CollisionShape::Kind::kBox;
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // box; cylinder (r, r, half length)
  double radius = 0.0;                                     // sphere, cylinder
  std::vector<Eigen::Vector4d> planes;                     // hull: n . p <= d, n unit
  Pose X_LS = Pose::Identity();
  /// Bounding sphere in the link frame.
  Eigen::Vector3d centre_L = Eigen::Vector3d::Zero();
  double bounding_radius = 0.0;
  /// Spheres (centre in the link frame, radius) covering the whole shape: the cells of at most
  /// kCoverCellM of its bounding box, inside ones included. A filter for distance queries: every
  /// point of the shape lies in one of the spheres, so anything farther than d + r from every
  /// centre is farther than d from the shape.
  std::vector<Eigen::Vector4d> cover_L;

  /// Signed distance (m) from p_S (in the shape frame) to the shape; negative inside. Exact for
  /// boxes, cylinders and spheres; for hulls a lower bound (see SignedDistanceIsExact).
  double SignedDistance(const Eigen::Vector3d& p_S) const;
  /// False for convex hulls, whose SignedDistance is the largest plane distance: never above the
  /// true distance, but below it near edges and corners.
  bool SignedDistanceIsExact() const { return kind != CollisionShape::Kind::kConvexHull; }
};

inline constexpr double kCoverCellM = 0.05;
/// Distances within this of a clearance count as at the clearance (m): rounding noise, not
/// geometry, would otherwise decide shapes that sit exactly on it.
inline constexpr double kDistanceToleranceM = 1e-9;

ShapeGeometry PrepareShape(const CollisionShape& shape);

/// True when two boxes (half extents, poses in a common frame), each inflated by margin / 2 along
/// its axes, are separated along one of the 15 axes of the separating-axis test. The inflated box
/// contains the box's Minkowski sum with a sphere of radius margin / 2, so `true` proves the boxes
/// are more than `margin` apart.
bool BoxesSeparated(const Eigen::Vector3d& half_a, const Pose& X_a, const Eigen::Vector3d& half_b,
                    const Pose& X_b, double margin);

/// Every link's prepared shapes, in RobotModel::links() order.
std::vector<std::vector<ShapeGeometry>> PrepareRobotGeometry(const RobotModel& model);

/// Signed distance from a point in B to a link with pose X_BL (min over its shapes; +inf when the
/// link has no collision shapes).
double LinkSignedDistance(const std::vector<ShapeGeometry>& shapes, const Pose& X_BL,
                          const Eigen::Vector3d& p_B);

}  // namespace whirl::twin
