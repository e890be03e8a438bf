#include "whirl/live/live_scene.h"

#include <stdexcept>

namespace whirl::live {

LiveScene CaptureScene(link::LinkRobot& robot, const twin::RobotModel& model,
                       const calibration::StoredCalibration& calibration, const std::string& calibration_file,
                       const LiveSceneOptions& options) {
  const std::string where = "the robot at " + robot.client().options().connect;
  RequireSameCamera(robot.capture_camera(), where, calibration.camera, calibration_file, options.camera);
  LiveFrame frame = CaptureFrame(robot, model);
  if (frame.depth_mm.empty()) {
    throw std::invalid_argument(where + " sent no depth with its frame: a scene needs the depth camera (is the "
                                "camera a depth camera, and its depth stream enabled in the bridge?)");
  }
  const calibration::PointCloud cloud = calibration::LiftDepth(frame.depth_mm, calibration.camera, calibration.X_BC,
                                                               options.lift);
  twin::Scene scene = twin::Scene::FromPoints(cloud.points, options.scene, &model, &frame.q);
  return {std::move(frame), std::move(scene)};
}

}  // namespace whirl::live
