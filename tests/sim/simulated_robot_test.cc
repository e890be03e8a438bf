#include "whirl/sim/simulated_robot.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "source_dir.h"
#include <opencv2/core.hpp>

#include "recording_robot.h"
#include "whirl/sim/kitchen_view.h"
#include "whirl/twin/config.h"
#include "whirl/twin/stretch_ik.h"

namespace whirl::sim {
namespace {

namespace fs = std::filesystem;
using whirl::testing::kSource;

// drawer_a, its robot, and the twin's scene from a simulated depth frame through the exact
// calibration, as the learner's screen is built.
struct Kitchen {
  Task task = LoadTaskYaml(kSource / "assets/tasks/drawer_a.yaml");
  twin::RobotModel robot = twin::RobotModel::LoadUrdf(task.robot_urdf);
  twin::StretchIk ik{robot};
  twin::DryRunConfig config;
  twin::Scene scene = SimScene(task, robot, task.X_BC, config.scene, /*seed=*/1);
  twin::Screen screen{robot, scene, config.screen};
  Eigen::VectorXd q_start = StartPositions(task, robot);

  // The drawer pulled 0.10 then 0.22 m from its handle, the fingers closing across the bar
  // (roll π/2), as tests/sim/physics_test.cc's true-handle pull.
  twin::Psi Pull(double depth_m = 0.0) const {
    const Eigen::Vector3d h = HandlePosition_B(task, task.object_start);
    const Eigen::Vector3d axis =
        (HandlePosition_B(task, task.object_start + 0.1) - h).normalized();
    const Eigen::Vector3d w = h - depth_m * axis;
    const Eigen::Vector3d m = h + 0.10 * axis, e = h + 0.22 * axis;
    twin::Psi psi;
    psi.v = {w.x(), w.y(), w.z(), m.x(), m.y(), m.z(), e.x(), e.y(), e.z(), 0.0, 0.0, M_PI / 2, 1.0};
    return psi;
  }
  twin::Trajectory Make(const twin::Psi& psi) const {
    return twin::MakeTrajectory(robot, ik, q_start, psi, config.trajectory);
  }
};

const Kitchen& TheKitchen() {
  static const Kitchen* s = new Kitchen;
  return *s;
}

TEST(SafetyFilter, PassesWhatTheScreenPassesAndNothingElse) {
  const Kitchen& s = TheKitchen();
  const twin::SafetyFilter filter(s.screen);
  twin::Verdict verdict;
  const auto ok = filter.Check(s.Make(s.Pull()), &verdict);
  ASSERT_TRUE(ok.has_value()) << verdict.reason << ": " << verdict.detail;
  EXPECT_TRUE(ok->verdict().ok);
  EXPECT_FALSE(ok->trajectory().steps.empty());

  // The grasp 25 cm behind the handle: the arm would have to reach past its 0.52 m.
  const auto deep = filter.Check(s.Make(s.Pull(0.25)), &verdict);
  EXPECT_FALSE(deep.has_value());
  EXPECT_FALSE(verdict.ok);
  EXPECT_EQ(verdict.reason, "joint_limit") << verdict.detail;

  // An empty trajectory is not executable, whatever the screen says.
  EXPECT_FALSE(filter.Check(twin::Trajectory{}, &verdict).has_value());
  EXPECT_FALSE(verdict.ok);
}

TEST(SimulatedRobot, ExecutesAPullAndFilmsIt) {
  const Kitchen& s = TheKitchen();
  const twin::SafetyFilter filter(s.screen);
  const auto screened = filter.Check(s.Make(s.Pull()));
  ASSERT_TRUE(screened.has_value());
  SimulatedRobot robot(s.task, s.robot);
  EXPECT_FALSE(robot.LastSuccess().has_value());
  const twin::RobotVideo video = robot.Execute(*screened, 1);
  // Frames every 0.5 s from 0 to the end (the trajectory and 0.5 s of settling), at 160 x 120.
  const double duration = screened->trajectory().duration_s() + 0.5;
  EXPECT_NEAR(static_cast<double>(video.colour.size()), std::ceil(duration / 0.5) + 1, 1.0);
  ASSERT_FALSE(video.colour.empty());
  EXPECT_EQ(video.colour.size(), video.depth.size());
  EXPECT_EQ(video.colour.size(), video.q_robot.size());
  EXPECT_EQ(video.colour[0].size(), cv::Size(160, 120));
  EXPECT_EQ(video.colour[0].type(), CV_8UC3);
  EXPECT_EQ(video.depth[0].type(), CV_16UC1);
  EXPECT_FALSE(video.stopped) << video.stop_reason;
  ASSERT_TRUE(robot.LastSuccess().has_value());
  EXPECT_TRUE(*robot.LastSuccess());
  EXPECT_GT(robot.last_outcome().object_displacement, 0.15);
  // The last frame shows the drawer open where it ended, not closed: within the drawer's pixels
  // (its label in either position), the last frame is nearer a noise-free render of the kitchen at
  // the drawer's end than at its start. (Sensor noise alone would make any two frames differ.)
  const SimKitchenView view(s.task, s.robot, 0.25);
  RgbdOptions exact;
  exact.depth_noise = false;
  exact.colour_noise_dn = 0;
  const double end = robot.last_object_positions().back();
  const RgbdFrame open = view.Render(KitchenPositions(s.task, end), &video.q_robot.back(), exact);
  const RgbdFrame closed = view.Render(KitchenPositions(s.task, s.task.object_start), &video.q_robot.back(), exact);
  const cv::Mat drawer = (open.label == kLabelObject) | (closed.label == kLabelObject);
  ASSERT_GT(cv::countNonZero(drawer), 50);
  const double to_open = cv::norm(video.colour.back(), open.colour_bgr, cv::NORM_L1, drawer);
  const double to_closed = cv::norm(video.colour.back(), closed.colour_bgr, cv::NORM_L1, drawer);
  std::printf("[drawer pixels] L1 of the last frame to the open render %.0f, to the closed one %.0f\n", to_open,
              to_closed);
  EXPECT_LT(to_open, 0.5 * to_closed) << "L1 in the drawer's pixels: to the open render " << to_open
                                      << ", to the closed one " << to_closed;
}

TEST(SimulatedRobot, EpisodesAreReproducibleFromTheirSeed) {
  const Kitchen& s = TheKitchen();
  const twin::SafetyFilter filter(s.screen);
  const auto screened = filter.Check(s.Make(s.Pull()));
  ASSERT_TRUE(screened.has_value());
  SimulatedRobot a(s.task, s.robot), b(s.task, s.robot);
  const twin::RobotVideo va = a.Execute(*screened, 7), vb = b.Execute(*screened, 7);
  ASSERT_EQ(va.colour.size(), vb.colour.size());
  for (std::size_t i = 0; i < va.colour.size(); ++i) {
    EXPECT_EQ(cv::norm(va.colour[i], vb.colour[i], cv::NORM_INF), 0.0) << "frame " << i;
  }
  // Another episode seed renders other noise.
  const twin::RobotVideo vc = a.Execute(*screened, 8);
  EXPECT_GT(cv::norm(va.colour.back(), vc.colour.back(), cv::NORM_L1), 0.0);
}

TEST(SimulatedRobot, RejectsInvalidOptions) {
  const Kitchen& s = TheKitchen();
  SimulatedRobotOptions o;
  o.frame_period_s = 0.0;
  EXPECT_THROW(SimulatedRobot(s.task, s.robot, o), std::invalid_argument);
  o = {};
  o.scale = 1.5;
  EXPECT_THROW(SimulatedRobot(s.task, s.robot, o), std::invalid_argument);
}

TEST(RecordingRobot, RecordsWhatItIsGiven) {
  const Kitchen& s = TheKitchen();
  const twin::SafetyFilter filter(s.screen);
  const auto screened = filter.Check(s.Make(s.Pull()));
  ASSERT_TRUE(screened.has_value());
  testing::RecordingRobot robot;
  const twin::RobotVideo v = robot.Execute(*screened, 0);
  ASSERT_EQ(robot.received().size(), 1u);
  EXPECT_EQ(robot.received()[0].steps.size(), screened->trajectory().steps.size());
  EXPECT_EQ(v.colour.size(), 3u);
}

}  // namespace
}  // namespace whirl::sim
