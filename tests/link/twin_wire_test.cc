#include "whirl/link/twin_wire.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "source_dir.h"
#include "whirl/twin/action.h"
#include "whirl/twin/stretch_ik.h"

namespace whirl::link {
namespace {

using nlohmann::json;

const twin::RobotModel& Stretch() {
  static const twin::RobotModel robot = twin::RobotModel::LoadUrdf(testing::kSource / "assets/stretch/stretch.urdf");
  return robot;
}

// The twin's trajectory of a drawer's prior, from a start posture of the Stretch.
twin::Trajectory DrawerTrajectory(Eigen::VectorXd* q_start) {
  const twin::RobotModel& robot = Stretch();
  *q_start = robot.PositionsFromMap({{"joint_lift", 0.59}, {"joint_arm", 0.1}}, robot.ZeroPositions(), "test");
  twin::Psi psi;
  psi.v = {0.05, -0.65, 0.62, 0.05, -0.55, 0.62, 0.05, -0.45, 0.62, 0, 0, 0, 1};
  const twin::StretchIk ik(robot);
  return twin::MakeTrajectory(robot, ik, *q_start, psi);
}

TEST(TwinWireTest, TheRobotsJointsWithUnboundedLimitsAsNull) {
  const RobotDescription d = DescribeModel(Stretch(), json::object());
  ASSERT_FALSE(d.joints.empty());
  EXPECT_EQ(d.joints.back().name, kGripperJoint);
  const JointLimits* lift = d.Find("joint_lift");
  ASSERT_NE(lift, nullptr);
  EXPECT_DOUBLE_EQ(lift->upper, 1.1);
  EXPECT_DOUBLE_EQ(lift->max_speed, 0.15);
  const JointLimits* yaw = d.Find("rotate_mobile_base");
  ASSERT_NE(yaw, nullptr);
  EXPECT_TRUE(std::isinf(yaw->lower));
  // On the wire an unbounded limit is null, and it reads back unbounded.
  const json j = ToJson(d);
  bool saw_null = false;
  for (const json& joint : j["joints"]) saw_null |= joint["lower"].is_null();
  EXPECT_TRUE(saw_null);
  const RobotDescription back = RobotDescriptionFromJson(j);
  EXPECT_TRUE(std::isinf(back.Find("rotate_mobile_base")->upper));
  EXPECT_DOUBLE_EQ(back.Find("joint_lift")->upper, 1.1);
}

TEST(TwinWireTest, ATrajectoryCrossesTheWireBitForBit) {
  Eigen::VectorXd q0;
  const twin::Trajectory t = DrawerTrajectory(&q0);
  ASSERT_GT(t.steps.size(), 10u);
  ASSERT_FALSE(t.ik_failure) << *t.ik_failure;
  // Through JSON text, as on the wire.
  const RobotDescription d = DescribeModel(Stretch(), json::object());
  JointTrajectory parsed;
  const json wire = json::parse(ToJson(ToWire(Stretch(), t)).dump());
  const auto refusal = ParseTrajectory(wire, d, &parsed);
  ASSERT_FALSE(refusal) << refusal->message;
  const json sim = json::parse(SimFields(t, 42).dump());
  const twin::Trajectory back = FromWire(Stretch(), parsed, sim, Stretch().ZeroPositions());
  ASSERT_EQ(back.steps.size(), t.steps.size());
  for (std::size_t k = 0; k < t.steps.size(); ++k) {
    EXPECT_EQ(back.steps[k].t_s, t.steps[k].t_s) << k;
    EXPECT_TRUE(back.steps[k].q == t.steps[k].q) << k;
    EXPECT_EQ(back.steps[k].gripper_closed, t.steps[k].gripper_closed) << k;
    EXPECT_EQ(back.steps[k].segment, t.steps[k].segment) << k;
    EXPECT_TRUE(back.steps[k].p_BG == t.steps[k].p_BG) << k;
    EXPECT_EQ(back.steps[k].contact_allowed, t.steps[k].contact_allowed) << k;
  }
  ASSERT_EQ(back.waypoints.size(), t.waypoints.size());
  for (std::size_t w = 0; w < t.waypoints.size(); ++w) EXPECT_TRUE(back.waypoints[w] == t.waypoints[w]);
  EXPECT_EQ(sim["episode_seed"].get<std::uint64_t>(), 42u);
}

TEST(TwinWireTest, WithoutTheSimFieldsOneMoveAndTheDefaultsForMissingJoints) {
  JointTrajectory w;
  w.joints = {"joint_lift", kGripperJoint};
  w.points = {{0.0, {0.5, 0.0}}, {1.0, {0.55, 1.0}}};
  Eigen::VectorXd q_default = Stretch().ZeroPositions();
  const int arm = Stretch().joints()[Stretch().JointIndex("joint_arm")].q_index;
  q_default[arm] = 0.2;
  const twin::Trajectory t = FromWire(Stretch(), w, json::object(), q_default);
  ASSERT_EQ(t.steps.size(), 2u);
  EXPECT_EQ(t.steps[1].q[arm], 0.2);
  EXPECT_TRUE(t.steps[1].gripper_closed);
  EXPECT_FALSE(t.steps[0].gripper_closed);
  EXPECT_TRUE(t.waypoints.empty());
  EXPECT_THROW(FromWire(Stretch(), w, json{{"steps", json::array()}}, q_default), std::invalid_argument);
}

TEST(TwinWireTest, CameraInfoRoundTripAndItsErrors) {
  calibration::CameraModel c;
  c.width_px = 160;
  c.height_px = 120;
  c.fx_px = 153.75;
  c.distortion = {0.1, -0.02, 0.001, 0.002, 0.0};
  const calibration::CameraModel back = CameraFromInfoJson(json::parse(CameraInfoJson(c).dump()));
  EXPECT_EQ(back.width_px, 160);
  EXPECT_EQ(back.fx_px, 153.75);
  EXPECT_EQ(back.distortion, c.distortion);
  json bad = CameraInfoJson(c);
  bad["camera_matrix"]["data"] = {1, 2};
  try {
    CameraFromInfoJson(bad);
    FAIL() << "a 2-number camera matrix was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("camera_matrix.data"), std::string::npos) << e.what();
  }
}

TEST(TwinWireTest, PngIsLosslessAndItsTypeIsChecked) {
  cv::Mat colour(12, 16, CV_8UC3), depth(12, 16, CV_16UC1);
  cv::randu(colour, 0, 255);
  cv::randu(depth, 0, 65535);
  const cv::Mat c = DecodePng(EncodePng(colour), CV_8UC3, "colour");
  const cv::Mat d = DecodePng(EncodePng(depth), CV_16UC1, "depth");
  EXPECT_EQ(cv::norm(c, colour, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(d, depth, cv::NORM_INF), 0.0);
  EXPECT_THROW(DecodePng(EncodePng(colour), CV_16UC1, "frame 3 depth"), std::invalid_argument);
  EXPECT_THROW(DecodePng("not a png", CV_8UC3, "frame 3 colour"), std::invalid_argument);
  EXPECT_TRUE(DecodePng("", CV_16UC1, "no depth").empty());
}

}  // namespace
}  // namespace whirl::link
