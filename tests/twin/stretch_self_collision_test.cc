// The shipped Stretch model against its own screen: the postures a user meets (the stow, the
// tasks' interactions) pass the self-collision check with its 5 mm clearance, and the folds the
// real robot cannot make are reported. assets/stretch/README.md, "Self-collision", has the ranges
// and where they come from (Hello Robot's official description, scripts/stretch-model/REPORT.md).

#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "whirl/twin/robot_model.h"
#include "whirl/twin/scene.h"
#include "whirl/twin/screen.h"

namespace whirl::twin {
namespace {

const std::filesystem::path kStretch = std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/stretch";

class StretchSelfCollisionTest : public ::testing::Test {
 protected:
  RobotModel robot_ = RobotModel::LoadUrdf(kStretch / "stretch.urdf");
  Scene empty_ = Scene::FromPoints({}, {});
  Screen screen_{robot_, empty_};

  Eigen::VectorXd Posture(double lift, double arm, double yaw, double pitch, double roll) const {
    Eigen::VectorXd q = robot_.ZeroPositions();
    q[Q("joint_lift")] = lift;
    q[Q("joint_arm")] = arm;
    q[Q("joint_wrist_yaw")] = yaw;
    q[Q("joint_wrist_pitch")] = pitch;
    q[Q("joint_wrist_roll")] = roll;
    return q;
  }
  int Q(const char* joint) const { return robot_.joints()[robot_.JointIndex(joint)].q_index; }
  // The screen's verdict, with the pair and distance when it fails.
  ::testing::AssertionResult Free(const Eigen::VectorXd& q) const {
    const Verdict v = screen_.CheckSelfCollision(q);
    if (v.ok) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "at " << q.transpose() << ": " << v.reason << " " << v.link
                                         << " " << v.distance_m.value_or(0) * 1000 << " mm";
  }
};

TEST_F(StretchSelfCollisionTest, TheShippedStowPasses) {
  // stretch_body's stow for this end of arm (assets/stretch/stow.yaml), as `--start` reads it.
  const auto stow = LoadJointsYaml(kStretch / "stow.yaml");
  const Eigen::VectorXd q = robot_.PositionsFromMap(stow, robot_.ZeroPositions(), "stow.yaml");
  EXPECT_EQ(q[Q("joint_wrist_yaw")], 3.0);
  EXPECT_EQ(q[Q("joint_wrist_pitch")], -0.62);
  EXPECT_TRUE(Free(q));
  // The stow is reached by folding the wrist at the stow's pitch: every yaw on the way is free.
  for (double yaw = -1.75; yaw <= 4.0; yaw += 0.05) {
    EXPECT_TRUE(Free(Posture(0.3, 0.0, yaw, -0.62, 0.0)));
  }
}

TEST_F(StretchSelfCollisionTest, InteractionPosturesPass) {
  // Where the tasks' samples go (Ψ's angles are drawn within a few tenths of a radian of the
  // neutral orientation): the lift above 0.35 m, any extension, yaw in [-0.3, 1.6], pitch from
  // straight down to 0.2 up, roll within 0.2 of level. Outside that the gripper's camera mount
  // comes within the clearance of the arm's end (negative yaw, pitch up) or of the pitch bracket
  // (roll beyond 0.23 at pitch -0.65), and the fingers of the base (lift 0.3, pointing down).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 5000; ++i) {
    const Eigen::VectorXd q = Posture(0.35 + 0.75 * U(rng), 0.52 * U(rng), -0.3 + 1.9 * U(rng),
                                      -1.57 + 1.77 * U(rng), -0.2 + 0.4 * U(rng));
    EXPECT_TRUE(Free(q));
  }
  // Pointing straight down, any roll, once the lift is clear of the base.
  for (int i = 0; i < 1000; ++i) {
    EXPECT_TRUE(Free(Posture(0.5 + 0.6 * U(rng), 0.52 * U(rng), -0.3 + 1.9 * U(rng), -1.57,
                             -3.14 + 6.28 * U(rng))));
  }
}

TEST_F(StretchSelfCollisionTest, FoldsTheRealRobotCannotMakeAreReported) {
  // At pitch 0 the gripper folded back over the arm (yaw beyond 3.55 rad) meets the outer tube,
  // as the real parts do (scripts/stretch-model/REPORT.md, section 3.2).
  const Verdict v = screen_.CheckSelfCollision(Posture(0.6, 0.1, 3.9, 0.0, 0.0));
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.reason, "self_collision");
  // With the arm retracted and the lift at 0 the wrist, which hangs under the arm, is in the base.
  const Verdict low = screen_.CheckSelfCollision(Posture(0.0, 0.0, 0.0, 0.0, 0.0));
  EXPECT_FALSE(low.ok);
  EXPECT_NE(low.link.find("base_link"), std::string::npos) << low.link;
}

}  // namespace
}  // namespace whirl::twin
