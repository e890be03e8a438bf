#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "whirl/prior/prior.h"
#include "whirl/prior/reach.h"

namespace whirl::prior {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;

const fs::path kSource = WHIRL_SOURCE_DIR;

// A prior whose hand track runs in a straight line from `from` to `to` (frames 0..n-1, 30 fps),
// the contact segment being the whole track; Ψ's waypoints are its start, middle and end, the
// gripper at neutral (pointing along -y of B), as ExtractHumanPrior would leave them.
HumanPrior StraightPull(const Vector3d& from, const Vector3d& to, int n = 61) {
  HumanPrior prior;
  prior.track.resize(n);
  for (int i = 0; i < n; ++i) {
    prior.track[i].frame = 100 + i;
    prior.track[i].t_s = i / 30.0;
    prior.track[i].p_BH = from + (to - from) * (static_cast<double>(i) / (n - 1));
  }
  prior.frame_interaction = 100;
  prior.frame_end = 100 + n - 1;
  prior.h_interaction_B = from;
  prior.h_end_B = to;
  prior.h_mid_B = 0.5 * (from + to);
  const Vector3d& m = prior.h_mid_B;
  prior.psi.v = {from.x(), from.y(), from.z(), m.x(), m.y(), m.z(), to.x(), to.y(), to.z(),
                 0.0,      0.0,      0.0,      1.0};
  return prior;
}

class ReachTest : public ::testing::Test {
 protected:
  ReachTest()
      : robot_(twin::RobotModel::LoadUrdf(kSource / "assets/stretch/stretch.urdf")),
        ik_(robot_),
        q0_(robot_.ZeroPositions()),
        arm_(robot_.joints()[robot_.JointIndex("joint_arm")].q_index) {}

  // The arm's extension with the grasp centre at p_BG, gripper neutral.
  double Arm(const Vector3d& p_BG) const { return ik_.Solve({p_BG, 0, 0, 0}, q0_).q[arm_]; }
  // The point at arm extension `arm` on the line y of B through (0, ., 0.7).
  Vector3d AtArm(double arm) const {
    const Vector3d a(0, -0.6, 0.7), b(0, -0.7, 0.7);
    const double t = (arm - Arm(a)) / (Arm(b) - Arm(a));  // the arm is linear along the line
    return a + t * (b - a);
  }

  twin::RobotModel robot_;
  twin::StretchIk ik_;
  Eigen::VectorXd q0_;
  int arm_;
};

TEST_F(ReachTest, AReachablePullIsLeftAsItIs) {
  HumanPrior prior = StraightPull(AtArm(0.45), AtArm(0.20));
  const twin::Psi before = prior.psi;
  KeepWithinReach(prior, robot_, ik_, q0_);
  EXPECT_FALSE(prior.reach.limited);
  EXPECT_EQ(prior.psi.v, before.v);
}

// The hand pulls from arm 0.45 m to -0.15 m (past the arm's 0 m, fully in). The robot follows it
// to the last track point that leaves the margin (0.02 m) and the retract (0.07 m) within the
// range: arm >= 0.09 m. The track is sampled every 1 cm of arm, so that point lies 0..1 cm above.
TEST_F(ReachTest, APullPastTheArmsRangeStopsWhereTheRetractStillFits) {
  HumanPrior prior = StraightPull(AtArm(0.45), AtArm(-0.15));
  const Vector3d h_end = prior.h_end_B, h_mid = prior.h_mid_B;
  KeepWithinReach(prior, robot_, ik_, q0_);
  ASSERT_TRUE(prior.reach.limited);
  EXPECT_EQ(prior.reach.joint, "joint_arm");
  const double arm_end = Arm(prior.psi.w_end());
  EXPECT_GE(arm_end, 0.09 - 1e-9);
  EXPECT_LE(arm_end, 0.10 + 1e-9);
  // w_mid half way along the followed part; w_interaction and the human's waypoints unchanged.
  EXPECT_NEAR(Arm(prior.psi.w_mid()), 0.5 * (0.45 + arm_end), 1e-6);
  EXPECT_NEAR((prior.psi.w_interaction() - AtArm(0.45)).norm(), 0.0, 1e-12);
  EXPECT_EQ(prior.h_end_B, h_end);
  EXPECT_EQ(prior.h_mid_B, h_mid);
  // The part followed: (0.45 - arm_end) of 0.60 m, and the frame and time of its end.
  EXPECT_NEAR(prior.reach.kept_arc_fraction, (0.45 - arm_end) / 0.60, 1e-6);
  EXPECT_EQ(prior.reach.frame_end, 100 + static_cast<int>(std::lround((0.45 - arm_end) / 0.01)));
  EXPECT_NEAR(prior.reach.t_end_s, (prior.reach.frame_end - 100) / 30.0, 1e-12);
}

// Nothing to follow: the contact is already out of reach (the screen then rejects Ψ), or the
// first step after it is.
TEST_F(ReachTest, NothingIsFollowedWhenTheContactIsOutOfReach) {
  HumanPrior prior = StraightPull(AtArm(0.60), AtArm(0.30));
  const twin::Psi before = prior.psi;
  KeepWithinReach(prior, robot_, ik_, q0_);
  EXPECT_FALSE(prior.reach.limited);
  EXPECT_EQ(prior.psi.v, before.v);

  HumanPrior sudden = StraightPull(AtArm(0.10), AtArm(-0.50), 3);
  const twin::Psi before_sudden = sudden.psi;
  KeepWithinReach(sudden, robot_, ik_, q0_);
  EXPECT_FALSE(sudden.reach.limited);
  EXPECT_EQ(sudden.psi.v, before_sudden.v);
}

TEST_F(ReachTest, ALargerRetractClearanceStopsEarlier) {
  HumanPrior a = StraightPull(AtArm(0.45), AtArm(-0.15));
  HumanPrior b = a;
  KeepWithinReach(a, robot_, ik_, q0_);
  ReachOptions more;
  more.retract_clearance_m = 0.15;
  KeepWithinReach(b, robot_, ik_, q0_, more);
  EXPECT_GE(Arm(b.psi.w_end()), 0.17 - 1e-9);
  EXPECT_GT(Arm(b.psi.w_end()), Arm(a.psi.w_end()) + 0.07);
}

TEST_F(ReachTest, NegativeMarginsAreRejected) {
  HumanPrior prior = StraightPull(AtArm(0.45), AtArm(-0.15));
  for (ReachOptions o : {ReachOptions{-0.01, 0.05, 0.07}, ReachOptions{0.02, -0.1, 0.07},
                         ReachOptions{0.02, 0.05, -0.07}}) {
    EXPECT_THROW(KeepWithinReach(prior, robot_, ik_, q0_, o), std::invalid_argument);
  }
}

}  // namespace
}  // namespace whirl::prior
