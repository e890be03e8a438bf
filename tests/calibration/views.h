#pragma once
// The calibration tests' data: the one generator of calibration views (sim/calibration_views.h),
// the URDF Stretch in kitchen A's drawer task, a set-up drawn per seed around that task's camera.

#include <filesystem>

#include "whirl/sim/calibration_views.h"
#include "whirl/sim/task.h"
#include "whirl/twin/robot_model.h"

namespace whirl::testing {

struct ViewsKitchen {
  twin::RobotModel robot;
  sim::Task task;
};

inline const ViewsKitchen& DefaultViewsKitchen() {
  static const ViewsKitchen kitchen = [] {
    const std::filesystem::path root(WHIRL_SOURCE_DIR);
    twin::RobotModel robot = twin::RobotModel::LoadUrdf(root / "assets/stretch/stretch.urdf");
    sim::Task task = sim::LoadTaskYaml(root / "assets/tasks/drawer_a.yaml", robot);
    return ViewsKitchen{std::move(robot), std::move(task)};
  }();
  return kitchen;
}

/// Views of a set-up drawn from `setup_seed`, poses and noise from `seed`.
inline sim::CalibrationViewOptions DrawnSetUp(std::uint64_t seed, std::uint64_t setup_seed) {
  sim::CalibrationViewOptions o;
  o.seed = seed;
  o.setup = sim::CalibrationSetupDraw{};
  o.setup->seed = setup_seed;
  return o;
}

inline sim::CalibrationViews RenderViews(const sim::CalibrationViewOptions& o) {
  const ViewsKitchen& k = DefaultViewsKitchen();
  return sim::RenderCalibrationViews(k.task, k.robot, o);
}

}  // namespace whirl::testing
