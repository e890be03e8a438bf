#pragma once
/// @file A robot's kinematic tree and collision geometry, read from URDF (urdfdom). The root link
/// is the base frame B (docs/notation.md, "Frames"): for the Stretch, `translate_mobile_base`
/// (prismatic along x) and `rotate_mobile_base` (continuous about z) are joints from B to
/// `base_link`, as the wheel odometry reports them. Poses follow Drake's notation: X_BL is link L
/// in B.

#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "whirl/common/pose.h"

namespace whirl::twin {


enum class JointType { kFixed, kPrismatic, kRevolute, kContinuous, kPlanar };

/// One collision element of a link, in the link frame. Meshes (STL, OBJ, DAE through assimp) are
/// turned into convex hulls when loaded.
struct CollisionShape {
  enum class Kind { kBox, kCylinder, kSphere, kConvexHull };
  Kind kind = Kind::kBox;
  /// kBox: full edge lengths (m); kCylinder: (radius, length, 0) along the shape's z;
  /// kSphere: (radius, 0, 0).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  /// kConvexHull: the hull's vertices in the shape frame (m), already scaled.
  std::vector<Eigen::Vector3d> hull_vertices;
  /// Pose of the shape in its link: X_LS.
  Pose X_LS = Pose::Identity();
  /// The colour (RGB, each 0–1) that the URDF gives this shape: the <material> of the link's
  /// <visual> with the same geometry and <origin>, when there is one with a colour. What the
  /// simulated cameras draw (sim/kitchen_view.h); no effect on collisions.
  std::optional<Eigen::Vector3d> colour_rgb;
};

struct Link {
  std::string name;
  std::vector<CollisionShape> collisions;
  /// Index of the joint whose child this link is; -1 for the root.
  int parent_joint = -1;
};

struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;
  int child_link = -1;
  /// Pose of the joint frame J in the parent link P at zero position: X_PJ (URDF <origin>).
  Pose X_PJ = Pose::Identity();
  /// Unit axis in J (URDF <axis>, default x).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  /// Limits (m or rad); continuous joints have lower = -inf, upper = +inf.
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  /// Maximum speed (m/s or rad/s) from URDF <limit velocity>; +inf when not given.
  double max_velocity = std::numeric_limits<double>::infinity();
  /// Index of the first position of this joint in the configuration vector q; -1 for fixed.
  /// Planar joints take two positions (the plane's two in-plane directions, x then y of J after
  /// aligning J's z with the axis).
  int q_index = -1;
  int num_positions() const;
};

class RobotModel {
 public:
  /// Reads a URDF. `package://NAME/...` URIs are resolved as ROS does, by looking for a folder
  /// NAME in each of `package_paths` (and in the URDF's folder and its parents); other relative
  /// mesh paths are resolved against the URDF's folder. Throws std::invalid_argument naming the
  /// file and the element at fault: missing file, malformed XML, unknown joint type, a mesh that
  /// cannot be found or read, a kinematic loop or a link with two parents.
  static RobotModel LoadUrdf(const std::filesystem::path& urdf,
                             const std::vector<std::filesystem::path>& package_paths = {});

  const std::string& name() const { return name_; }
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  /// Links in an order where every parent comes before its children (links()[0] is the root).
  const std::vector<int>& topological_order() const { return order_; }
  int num_positions() const { return num_positions_; }

  /// Indices by name; throw std::invalid_argument naming the unknown name.
  int LinkIndex(const std::string& name) const;
  int JointIndex(const std::string& name) const;
  bool HasJoint(const std::string& name) const;

  /// The configuration with every joint at 0 clamped into its limits.
  Eigen::VectorXd ZeroPositions() const;
  /// Sets q from a name -> position map (joints.yaml); throws naming a joint that is not in the
  /// model or a value outside its limits (`where` prefixes the message, e.g. the file).
  Eigen::VectorXd PositionsFromMap(const std::map<std::string, double>& positions,
                                   const Eigen::VectorXd& start, const std::string& where) const;

  /// Poses of every link in the root frame B: X_BL[i] for links()[i].
  std::vector<Pose> ForwardKinematics(const Eigen::VectorXd& q) const;
  /// Fills a preallocated vector (no allocation on the hot path).
  void ForwardKinematics(const Eigen::VectorXd& q, std::vector<Pose>* X_BL) const;

  /// True for pairs of links that touch by construction (parent-child through a joint, or both
  /// children of the same link through fixed joints) and are not checked for self-collision.
  bool AreAdjacent(int link_a, int link_b) const;

 private:
  std::string name_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<int> order_;
  std::map<std::string, int> link_index_, joint_index_;
  int num_positions_ = 0;
  std::vector<char> adjacent_;  // links x links, row-major (AreAdjacent)
};

/// Reads joints.yaml (a mapping joint name -> position); throws naming the file and the entry.
std::map<std::string, double> LoadJointsYaml(const std::filesystem::path& path);
/// Writes joints.yaml (atomically), headed by the comment `about` when not empty.
void SaveJointsYaml(const std::map<std::string, double>& joints, const std::filesystem::path& path,
                    const std::string& about = "");

}  // namespace whirl::twin
