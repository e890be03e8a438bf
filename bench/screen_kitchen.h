#pragma once
// The screen's benchmark scene, shared by bench_screen and bench_screen_fcl so both measure the
// same thing: the scene the learner screens against in simulated kitchen A's drawer task (as
// sim::SimScene builds it) — one 640x480 depth frame (D415 noise, seed 0) of the kitchen with the
// Stretch at the task's start posture, lifted into B through the task's X_BC and voxelised at
// 2 cm with the robot's own points removed — and the trajectories of 30 residuals (seed 1) drawn
// around a pull at the drawer's handle, every step of which is a configuration to check.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>

#include "whirl/calibration/depth_lifting.h"
#include "whirl/sim/kitchen_view.h"
#include "whirl/sim/task.h"
#include "whirl/twin/screen.h"

namespace whirl::bench {

struct ScreenKitchen {
  twin::RobotModel robot =
      twin::RobotModel::LoadUrdf(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf");
  sim::Task task = sim::LoadTaskYaml(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/tasks/drawer_a.yaml", robot);
  twin::StretchIk ik{robot};
  Eigen::VectorXd q0;
  calibration::PointCloud cloud;
  std::unique_ptr<twin::Scene> scene;
  std::unique_ptr<twin::Screen> screen;
  std::vector<twin::Psi> batch;
  std::vector<twin::TrajectoryStep> steps;  // every step of the batch's trajectories
  std::vector<Eigen::Vector3d> step_w_int;

  ScreenKitchen() {
    q0 = sim::StartPositions(task, robot);
    sim::RgbdOptions rgbd;
    rgbd.seed = 0;
    const sim::RgbdFrame frame =
        sim::SimKitchenView(task, robot).Render(sim::KitchenPositions(task, task.object_start), &q0, rgbd);
    cloud = calibration::DepthLifter(task.camera).Lift(frame.depth_mm, task.X_BC);
    scene = std::make_unique<twin::Scene>(twin::Scene::FromPoints(cloud.points, {}, &robot, &q0));
    screen = std::make_unique<twin::Screen>(robot, *scene);
    std::mt19937_64 rng(1);
    std::normal_distribution<double> n(0, 1);
    const auto scale = twin::DefaultPsiScale();
    twin::Psi prior;
    prior.v = {0.0, -0.8, 0.8, 0.0, -0.7, 0.8, 0.0, -0.65, 0.8, 0, 0, 0, 1};
    for (int i = 0; i < 30; ++i) {
      twin::Psi d;
      for (int k = 0; k < twin::kPsiSize; ++k) d.v[k] = n(rng) * scale[k];
      batch.push_back(prior + d);
      const auto t = twin::MakeTrajectory(robot, ik, q0, batch.back());
      for (const auto& s : t.steps) {
        steps.push_back(s);
        step_w_int.push_back(t.w_interaction);
      }
    }
    std::fprintf(stderr, "scene: %zu points lifted, %d obstacle voxels; %zu configurations in the batch\n",
                 cloud.size(), scene->stats().obstacle_voxels, steps.size());
  }
};

}  // namespace whirl::bench
