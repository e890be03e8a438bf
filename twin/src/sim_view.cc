#include "whirl/twin/sim_view.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "whirl/calibration/depth_lifting.h"
#include "whirl/twin/sim_human.h"

namespace whirl::twin {

calibration::CameraModel ScaledCamera(const calibration::CameraModel& camera, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw std::invalid_argument("camera scale must be > 0, got " + std::to_string(scale));
  }
  calibration::CameraModel scaled = camera;
  scaled.width_px = static_cast<int>(std::lround(camera.width_px * scale));
  scaled.height_px = static_cast<int>(std::lround(camera.height_px * scale));
  if (scaled.width_px < 8 || scaled.height_px < 8) {
    throw std::invalid_argument("camera scale " + std::to_string(scale) + " leaves " +
                                std::to_string(scaled.width_px) + "x" +
                                std::to_string(scaled.height_px) + " px (at least 8x8 needed)");
  }
  // Scale the actual ratio of the rounded sizes, so that the image's edges stay where they were.
  const double sx = static_cast<double>(scaled.width_px) / camera.width_px;
  const double sy = static_cast<double>(scaled.height_px) / camera.height_px;
  scaled.fx_px = camera.fx_px * sx;
  scaled.fy_px = camera.fy_px * sy;
  scaled.cx_px = (camera.cx_px + 0.5) * sx - 0.5;
  scaled.cy_px = (camera.cy_px + 0.5) * sy - 0.5;
  return scaled;
}

SimKitchenView::SimKitchenView(const Task& task, const RobotModel& robot, double scale)
    : task_(task), robot_(robot), camera_(ScaledCamera(task.camera, scale), task.X_WB * task.X_BC) {}

RenderShape FloorRenderShape() {
  RenderShape floor;
  floor.shape.kind = CollisionShape::Kind::kBox;
  floor.shape.size = Eigen::Vector3d(8, 8, 0.02);
  floor.X_WL.translation() = Eigen::Vector3d(0, 0, -0.01);
  floor.label = kLabelFloor;
  floor.colour_bgr = {110, 120, 125};
  return floor;
}

std::vector<RenderShape> KitchenRenderShapes(const Task& task, const Eigen::VectorXd& q_kitchen) {
  const RobotModel& kitchen = task.kitchen;
  const int object_joint = kitchen.JointIndex(task.object_joint);
  const int handle = kitchen.LinkIndex(task.handle_link);
  std::vector<bool> object_link(kitchen.links().size(), false);
  for (int link : kitchen.topological_order()) {
    const int j = kitchen.links()[link].parent_joint;
    if (j < 0) continue;
    object_link[link] = j == object_joint || object_link[kitchen.joints()[j].parent_link];
  }
  std::vector<RenderShape> shapes;
  const std::vector<Pose> X_WL = kitchen.ForwardKinematics(q_kitchen);
  for (std::size_t i = 0; i < kitchen.links().size(); ++i) {
    // Without a colour in the URDF (BGR): the carcass light grey, the moving front
    // wood-coloured, the handle metal grey.
    const cv::Vec3b fallback = static_cast<int>(i) == handle ? cv::Vec3b(150, 150, 155)
                               : object_link[i]              ? cv::Vec3b(70, 115, 165)
                                                             : cv::Vec3b(190, 200, 205);
    for (const CollisionShape& s : kitchen.links()[i].collisions) {
      cv::Vec3b colour = fallback;
      if (s.colour_rgb) {
        for (int c = 0; c < 3; ++c) {
          colour[2 - c] = static_cast<unsigned char>(std::lround(255.0 * (*s.colour_rgb)[c]));
        }
      }
      shapes.push_back({s, X_WL[i], object_link[i] ? kLabelObject : kLabelKitchen, colour});
    }
  }
  return shapes;
}

RgbdFrame SimKitchenView::Render(const Eigen::VectorXd& q_kitchen, const Eigen::VectorXd* q_robot,
                                 const RgbdOptions& options,
                                 const std::vector<RenderShape>& extra) const {
  std::vector<RenderShape> shapes = KitchenRenderShapes(task_, q_kitchen);
  shapes.push_back(FloorRenderShape());
  if (q_robot != nullptr) {
    for (RenderShape& r : ShapesOf(robot_, *q_robot, task_.X_WB, kLabelRobot, {60, 60, 60})) {
      shapes.push_back(std::move(r));
    }
  }
  shapes.insert(shapes.end(), extra.begin(), extra.end());
  return camera_.Render(shapes, {}, options);
}

Scene SimScene(const Task& task, const RobotModel& robot, const Pose& X_BC_estimated,
               const SceneOptions& options, std::uint64_t seed) {
  const SimKitchenView view(task, robot);
  const Eigen::VectorXd q_start = StartPositions(task, robot);
  RgbdOptions rgbd;
  rgbd.seed = seed;
  const RgbdFrame frame = view.Render(KitchenPositions(task, task.object_start), &q_start, rgbd);
  const calibration::PointCloud cloud =
      calibration::LiftDepth(frame.depth_mm, task.camera, X_BC_estimated);
  return Scene::FromPoints(cloud.points, options, &robot, &q_start);
}

}  // namespace whirl::twin
