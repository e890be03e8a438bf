#include "whirl/twin/config.h"

#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "test_tmp.h"

namespace whirl::twin {
namespace {

TEST(DryRunConfigTest, ShippedConfigHoldsTheDefaults) {
  const DryRunConfig c =
      LoadDryRunConfigYaml(std::filesystem::path(WHIRL_SOURCE_DIR) / "assets/config/screen.yaml");
  const DryRunConfig d;
  EXPECT_EQ(c.scene.resolution_m, d.scene.resolution_m);
  EXPECT_EQ(c.scene.floor_height_m, d.scene.floor_height_m);
  EXPECT_EQ(c.trajectory.approach_m, d.trajectory.approach_m);
  EXPECT_NEAR(c.trajectory.max_step_rad, d.trajectory.max_step_rad, 1e-7);
  EXPECT_EQ(c.trajectory.speeds, d.trajectory.speeds);
  EXPECT_EQ(c.screen.max_speeds, d.screen.max_speeds);
  EXPECT_TRUE(c.screen.workspace_B.min().isApprox(d.screen.workspace_B.min()));
  EXPECT_TRUE(c.screen.workspace_B.max().isApprox(d.screen.workspace_B.max()));
  EXPECT_EQ(c.screen.clearance_m, d.screen.clearance_m);
  EXPECT_EQ(c.screen.contact_radius_m, d.screen.contact_radius_m);
}

TEST(DryRunConfigTest, ErrorsNameTheKey) {
  const auto path = whirl::testing::UniqueTempPath("whirl_screen_config.yaml");
  auto error_of = [&](const std::string& text) {
    std::ofstream(path) << text;
    try {
      LoadDryRunConfigYaml(path);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("screen:\n  clearence_m: 0.01\n").find("unknown field 'screen.clearence_m'"), std::string::npos);
  EXPECT_NE(error_of("screen:\n  workspace_min: [0, 0]\n").find("'screen.workspace_min' must be a list of 3"), std::string::npos);
  EXPECT_NE(error_of("trajectory:\n  speeds:\n    joint_lift: fast\n").find("'trajectory.speeds.joint_lift' is 'fast', not a number"), std::string::npos);
  EXPECT_NE(error_of("screen:\n  clearance_m: -1\n").find("clearances must be >= 0"), std::string::npos);
  EXPECT_NE(error_of("screen:\n  gripper_root_joint: [a, b]\n").find("field 'screen.gripper_root_joint' must be a non-empty string"), std::string::npos);
  EXPECT_NE(error_of("{scene: 1}: {}\n").find("a key that is not a name"), std::string::npos);
  EXPECT_NE(error_of("screen:\n  [a]: 1\n").find("field 'screen' has a key that is not a name"), std::string::npos);
  EXPECT_NE(error_of("screen:\n  [a]: 1\n").find(path.string()), std::string::npos);
  EXPECT_EQ(error_of("screen:\n  clearance_m: 0.03\n"), "");
  // Which keys the file named: a scene file's own resolution may only be overridden by name.
  std::ofstream(path) << "scene:\n  resolution_m: 0.05\n";
  const DryRunConfig given = LoadDryRunConfigYaml(path);
  EXPECT_EQ(given.given, (std::set<std::string>{"scene.resolution_m"}));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace whirl::twin
