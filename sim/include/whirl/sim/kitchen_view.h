#pragma once
/// @file What the simulated kitchen's camera sees, and the twin's scene built from it the way the
/// real system builds one (docs/simulated-kitchen.md): the task's kitchen with its objects at a
/// configuration, the floor and the robot, rendered through the task's camera at X_WC = X_WB·X_BC;
/// and the scene from one depth frame of the robot at its start posture, lifted through the
/// *estimated* calibration and self-filtered (twin/scene.h), so that calibration error and depth
/// noise reach the screen as they would in a real kitchen.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "whirl/calibration/camera_model.h"
#include "whirl/sim/rgbd_camera.h"
#include "whirl/sim/task.h"
#include "whirl/twin/robot_model.h"
#include "whirl/twin/scene.h"

namespace whirl::sim {

/// Body labels of the simulated kitchen's renders (label images).
inline constexpr std::uint16_t kLabelRobot = 1;
inline constexpr std::uint16_t kLabelKitchen = 2;
inline constexpr std::uint16_t kLabelTag = 3;     // an AprilTag (the calibration views)
inline constexpr std::uint16_t kLabelFloor = 4;
inline constexpr std::uint16_t kLabelObject = 5;  // the task's moving part and its handle
inline constexpr std::uint16_t kLabelHand = 6;    // the demonstrating hand and its forearm
inline constexpr std::uint16_t kLabelOtherHand = 7;
/// The demonstrator's body: torso, neck, head, legs and upper arms (human_demo.h).
inline constexpr std::uint16_t kLabelPerson = 8;

/// The floor every simulated view stands on: an 8 × 8 m box 2 cm thick, its top at z = 0 of W,
/// grey, labelled kLabelFloor.
twin::RenderShape FloorRenderShape();

/// The kitchen at `q_kitchen` as every simulated camera draws it — the robot's, the
/// demonstration's and the calibration views' — so that the same kitchen looks the same in each:
/// each collision shape in the colour of the URDF's <visual> that draws it
/// (CollisionShape::colour_rgb); a shape without one in a fixed palette (the task's moving part
/// wood-coloured, its handle grey, the rest light grey). The task's moving part (the links below
/// its object joint) is labelled kLabelObject, the rest kLabelKitchen. (Why every camera draws it
/// the same way: docs/simulated-kitchen.md, "Simulated RGB-D camera", its item
/// "One kitchen, its URDF's colours".)
std::vector<twin::RenderShape> KitchenRenderShapes(const Task& task, const Eigen::VectorXd& q_kitchen);

class SimKitchenView {
 public:
  /// Keeps references to `task` and `robot`. `scale` as twin::ScaledCamera.
  SimKitchenView(const Task& task, const twin::RobotModel& robot, double scale = 1.0);

  /// The kitchen at `q_kitchen` (labels: fixed parts kLabelKitchen, the task's object joint's
  /// moving links kLabelObject), the floor (kLabelFloor), the robot at `*q_robot` unless null
  /// (kLabelRobot), `extra` shapes (placed in W) and `tags` (printed tags placed in W, e.g. the
  /// calibration card on the gripper: TagCardAt).
  RgbdFrame Render(const Eigen::VectorXd& q_kitchen, const Eigen::VectorXd* q_robot,
                   const RgbdOptions& options, const std::vector<twin::RenderShape>& extra = {},
                   const std::vector<RenderTag>& tags = {}) const;

  const calibration::CameraModel& camera() const { return camera_.camera(); }
  const SimulatedRgbdCamera& rgbd_camera() const { return camera_; }

 private:
  const Task& task_;
  const twin::RobotModel& robot_;
  SimulatedRgbdCamera camera_;
};

/// The twin's scene of the task: one depth frame (D415 noise, seeded) of the kitchen at the
/// task's start with the robot at its start posture, lifted through `X_BC_estimated` and
/// the robot's own points removed at the start
/// posture; the intrinsics are the task's camera. Throws what LiftDepth and Scene::FromPoints throw.
twin::Scene SimScene(const Task& task, const twin::RobotModel& robot, const Pose& X_BC_estimated,
               const twin::SceneOptions& options, std::uint64_t seed);

}  // namespace whirl::sim
