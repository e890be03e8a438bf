#include "whirl/twin/robot_model.h"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <random>

#include <gtest/gtest.h>

#include "test_tmp.h"

// Counts heap allocations, to check that ForwardKinematics into a sized vector allocates nothing.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// GCC cannot see that the replaced operator new above is malloc.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace whirl::twin {
namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(WHIRL_SOURCE_DIR) / "tests/twin/data";
const fs::path kStretch = fs::path(WHIRL_SOURCE_DIR) / "assets/stretch/stretch.urdf";

std::string LoadError(const fs::path& urdf, const std::vector<fs::path>& package_paths = {}) {
  try {
    RobotModel::LoadUrdf(urdf, package_paths);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

// A folder under the system's temporary folder, removed at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& name) : path_(whirl::testing::UniqueTempPath(name)) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  fs::path Write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return path_ / name;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// ---------------------------------------------------------------------------------------------
// Errors: each names the file and the element at fault.

TEST(RobotModelErrorTest, MissingFile) {
  const std::string e = LoadError(kData / "no_such_robot.urdf");
  EXPECT_TRUE(Contains(e, "no_such_robot.urdf")) << e;
  EXPECT_TRUE(Contains(e, "file not found")) << e;
}

TEST(RobotModelErrorTest, MalformedXml) {
  const std::string e = LoadError(kData / "malformed.urdf");
  EXPECT_TRUE(Contains(e, "malformed.urdf:")) << e;
  EXPECT_TRUE(Contains(e, "malformed XML")) << e;
}

TEST(RobotModelErrorTest, NotARobot) {
  TempDir dir("whirl_robot_model_not_a_robot");
  const std::string e = LoadError(dir.Write("scene.urdf", "<scene><link name=\"a\"/></scene>"));
  EXPECT_TRUE(Contains(e, "scene.urdf")) << e;
  EXPECT_TRUE(Contains(e, "<robot>")) << e;
}

TEST(RobotModelErrorTest, UnknownJointType) {
  const std::string e = LoadError(kData / "bad_joint_type.urdf");
  EXPECT_TRUE(Contains(e, "bad_joint_type.urdf:5:")) << e;  // the line of the <joint>
  EXPECT_TRUE(Contains(e, "'shoulder'")) << e;
  EXPECT_TRUE(Contains(e, "unknown type 'ball'")) << e;
}

TEST(RobotModelErrorTest, UrdfdomReasonIsPassedOn) {
  const std::string e = LoadError(kData / "missing_limits.urdf");
  EXPECT_TRUE(Contains(e, "missing_limits.urdf")) << e;
  EXPECT_TRUE(Contains(e, "elbow")) << e;
  EXPECT_TRUE(Contains(e, "limits")) << e;
}

TEST(RobotModelErrorTest, KinematicLoop) {
  std::string e = LoadError(kData / "cycle.urdf");
  EXPECT_TRUE(Contains(e, "cycle.urdf")) << e;
  EXPECT_TRUE(Contains(e, "kinematic loop through links a -> b -> c -> a")) << e;
  e = LoadError(kData / "cycle_below_root.urdf");
  EXPECT_TRUE(Contains(e, "cycle_below_root.urdf")) << e;
  EXPECT_TRUE(Contains(e, "kinematic loop through links b -> c -> b")) << e;
}

TEST(RobotModelErrorTest, TwoParentsAndTwoRoots) {
  std::string e = LoadError(kData / "two_parents.urdf");
  EXPECT_TRUE(Contains(e, "two_parents.urdf")) << e;
  EXPECT_TRUE(Contains(e, "link 'tip' has two parents")) << e;
  EXPECT_TRUE(Contains(e, "'base_tip'")) << e;
  EXPECT_TRUE(Contains(e, "'left_tip'")) << e;

  TempDir dir("whirl_robot_model_two_roots");
  e = LoadError(dir.Write("two_roots.urdf",
                          "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/></robot>"));
  EXPECT_TRUE(Contains(e, "two_roots.urdf")) << e;
  EXPECT_TRUE(Contains(e, "2 links ('a', 'b') have no parent joint")) << e;
}

TEST(RobotModelErrorTest, UndefinedLinkAndDuplicates) {
  TempDir dir("whirl_robot_model_undefined");
  std::string e = LoadError(
      dir.Write("undefined.urdf",
                "<robot name=\"r\">\n<link name=\"a\"/>\n<joint name=\"j\" type=\"fixed\"><parent "
                "link=\"a\"/><child link=\"ghost\"/></joint>\n</robot>"));
  EXPECT_TRUE(Contains(e, "undefined.urdf:3: joint 'j' names the link 'ghost'")) << e;
  e = LoadError(dir.Write("twice.urdf",
                          "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"a\"/>\n</robot>"));
  EXPECT_TRUE(Contains(e, "twice.urdf:3: link 'a' is defined twice")) << e;
}

TEST(RobotModelErrorTest, Meshes) {
  std::string e = LoadError(kData / "missing_mesh.urdf");
  EXPECT_TRUE(Contains(e, "missing_mesh.urdf: link 'base', <collision> 0")) << e;
  EXPECT_TRUE(Contains(e, "meshes/no_such_mesh.stl")) << e;
  EXPECT_TRUE(Contains(e, "not found")) << e;

  e = LoadError(kData / "unknown_package.urdf");
  EXPECT_TRUE(Contains(e, "unknown_package.urdf: link 'base'")) << e;
  EXPECT_TRUE(Contains(e, "package 'no_such_package'")) << e;
  EXPECT_TRUE(Contains(e, kData.string())) << e;  // the folders searched are listed

  e = LoadError(kData / "unreadable_mesh.urdf");
  EXPECT_TRUE(Contains(e, "unreadable_mesh.urdf: link 'base'")) << e;
  EXPECT_TRUE(Contains(e, "not_a_mesh.stl cannot be read")) << e;

  e = LoadError(kData / "flat_mesh.urdf");
  EXPECT_TRUE(Contains(e, "flat_mesh.urdf: link 'base'")) << e;
  EXPECT_TRUE(Contains(e, "flat or degenerate")) << e;
}

// ---------------------------------------------------------------------------------------------
// Structure and forward kinematics of a small hand-computed robot.

TEST(RobotModelTest, ThreeLinkStructure) {
  const RobotModel robot = RobotModel::LoadUrdf(kData / "three_link.urdf");
  EXPECT_EQ(robot.name(), "three_link");
  ASSERT_EQ(robot.links().size(), 5u);
  ASSERT_EQ(robot.joints().size(), 4u);
  EXPECT_EQ(robot.links()[0].name, "base");
  EXPECT_EQ(robot.links()[0].parent_joint, -1);
  // Depth first in file order: slide, hinge, tool_mount, then spin.
  EXPECT_EQ(robot.num_positions(), 3);
  EXPECT_EQ(robot.joints()[robot.JointIndex("slide")].q_index, 0);
  EXPECT_EQ(robot.joints()[robot.JointIndex("hinge")].q_index, 1);
  EXPECT_EQ(robot.joints()[robot.JointIndex("tool_mount")].q_index, -1);
  EXPECT_EQ(robot.joints()[robot.JointIndex("spin")].q_index, 2);
  // Parents before children; link and joint indices agree.
  ASSERT_EQ(robot.topological_order().size(), robot.links().size());
  std::vector<int> position(robot.links().size());
  for (size_t k = 0; k < robot.topological_order().size(); ++k) {
    position[robot.topological_order()[k]] = static_cast<int>(k);
  }
  for (size_t i = 0; i < robot.links().size(); ++i) {
    const Link& link = robot.links()[i];
    EXPECT_EQ(robot.LinkIndex(link.name), static_cast<int>(i));
    if (link.parent_joint < 0) continue;
    const Joint& j = robot.joints()[link.parent_joint];
    EXPECT_EQ(j.child_link, static_cast<int>(i));
    EXPECT_LT(position[j.parent_link], position[i]);
  }

  const Joint& slide = robot.joints()[robot.JointIndex("slide")];
  EXPECT_EQ(slide.type, JointType::kPrismatic);
  EXPECT_EQ(slide.lower, -1.0);
  EXPECT_EQ(slide.upper, 1.0);
  EXPECT_EQ(slide.max_velocity, 0.5);
  const Joint& hinge = robot.joints()[robot.JointIndex("hinge")];
  EXPECT_EQ(hinge.type, JointType::kRevolute);
  EXPECT_NEAR((hinge.axis - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);  // "0 0 2", normalised
  const Joint& spin = robot.joints()[robot.JointIndex("spin")];
  EXPECT_EQ(spin.type, JointType::kContinuous);
  EXPECT_TRUE(std::isinf(spin.lower) && spin.lower < 0);
  EXPECT_TRUE(std::isinf(spin.upper) && spin.upper > 0);
  EXPECT_TRUE(std::isinf(spin.max_velocity));  // no <limit> given
  EXPECT_EQ(robot.joints()[robot.JointIndex("tool_mount")].type, JointType::kFixed);

  // Zero clamped into the limits: the hinge's range is [0.2, 3].
  const Eigen::VectorXd q0 = robot.ZeroPositions();
  EXPECT_EQ(q0, Eigen::Vector3d(0.0, 0.2, 0.0));

  EXPECT_THROW(robot.LinkIndex("nope"), std::invalid_argument);
  EXPECT_THROW(robot.JointIndex("nope"), std::invalid_argument);
  EXPECT_FALSE(robot.HasJoint("nope"));
  EXPECT_TRUE(robot.HasJoint("hinge"));
}

TEST(RobotModelTest, ThreeLinkCollisions) {
  const RobotModel robot = RobotModel::LoadUrdf(kData / "three_link.urdf");
  const auto& carriage = robot.links()[robot.LinkIndex("carriage")].collisions;
  ASSERT_EQ(carriage.size(), 2u);
  EXPECT_EQ(carriage[0].kind, CollisionShape::Kind::kBox);
  EXPECT_EQ(carriage[0].size, Eigen::Vector3d(0.2, 0.1, 0.1));
  EXPECT_NEAR((carriage[0].X_LS.translation() - Eigen::Vector3d(0, 0, 0.05)).norm(), 0, 1e-15);
  EXPECT_EQ(carriage[1].kind, CollisionShape::Kind::kCylinder);
  EXPECT_EQ(carriage[1].size, Eigen::Vector3d(0.02, 0.5, 0));
  // rpy (pi/2, 0, 0): the cylinder's axis (its z) along -y of the link. urdfdom's rpy to
  // quaternion conversion is exact to ~1e-16.
  EXPECT_NEAR(
      (carriage[1].X_LS.linear() * Eigen::Vector3d::UnitZ() + Eigen::Vector3d::UnitY()).norm(), 0.0,
      1e-12);
  const auto& tool = robot.links()[robot.LinkIndex("tool")].collisions;
  ASSERT_EQ(tool.size(), 1u);
  EXPECT_EQ(tool[0].kind, CollisionShape::Kind::kSphere);
  EXPECT_EQ(tool[0].size.x(), 0.03);
  EXPECT_TRUE(robot.links()[robot.LinkIndex("turntable")].collisions.empty());
}

// A collision takes the colour of the <visual> that draws it (the same geometry and origin): a
// named material defined at the top, or one given in place; a visual elsewhere, of another size
// or without a colour gives none.
TEST(RobotModelTest, CollisionsTakeTheColourOfTheirVisual) {
  const TempDir dir("whirl_robot_colours");
  const fs::path urdf = dir.Write("colours.urdf", R"(<robot name="colours">
  <material name="oak"><color rgba="0.72 0.56 0.38 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 0.5"/><geometry><box size="1 0.5 0.2"/></geometry><material name="oak"/></visual>
    <collision><origin xyz="0 0 0.5"/><geometry><box size="1 0.5 0.2"/></geometry></collision>
    <visual><origin xyz="0 0 1" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.3"/></geometry>
      <material name="red"><color rgba="1 0 0 1"/></material></visual>
    <collision><origin xyz="0 0 1" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.3"/></geometry></collision>
    <visual><origin xyz="0 0 2"/><geometry><sphere radius="0.1"/></geometry><material name="oak"/></visual>
    <collision><origin xyz="0 0 2.01"/><geometry><sphere radius="0.1"/></geometry></collision>
    <visual><origin xyz="1 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry><material name="oak"/></visual>
    <collision><origin xyz="1 0 0"/><geometry><box size="0.1 0.1 0.2"/></geometry></collision>
    <visual><origin xyz="2 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
    <collision><origin xyz="2 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
    <collision><origin xyz="3 0 0"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
</robot>)");
  const RobotModel robot = RobotModel::LoadUrdf(urdf);
  const auto& shapes = robot.links()[robot.LinkIndex("base")].collisions;
  ASSERT_EQ(shapes.size(), 6u);
  ASSERT_TRUE(shapes[0].colour_rgb.has_value());
  EXPECT_NEAR((*shapes[0].colour_rgb - Eigen::Vector3d(0.72, 0.56, 0.38)).norm(), 0.0, 1e-6);
  ASSERT_TRUE(shapes[1].colour_rgb.has_value());
  EXPECT_NEAR((*shapes[1].colour_rgb - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-6);
  EXPECT_FALSE(shapes[2].colour_rgb.has_value()) << "a visual 1 cm away is not this collision's";
  EXPECT_FALSE(shapes[3].colour_rgb.has_value()) << "a visual of another size";
  EXPECT_FALSE(shapes[4].colour_rgb.has_value()) << "a visual without a material";
  EXPECT_FALSE(shapes[5].colour_rgb.has_value()) << "no visual";
}

// Every collision of the shipped kitchens has its visual's colour (the files repeat each
// collision box as a visual: docs/kitchens-and-tasks.md).
TEST(RobotModelTest, ShippedKitchensColourEveryCollision) {
  for (const char* k : {"kitchen_a", "kitchen_b", "kitchen_c", "kitchen_d", "kitchen_e"}) {
    const RobotModel kitchen =
        RobotModel::LoadUrdf(fs::path(WHIRL_SOURCE_DIR) / "assets/kitchen" / (std::string(k) + ".urdf"));
    int shapes = 0;
    for (const Link& l : kitchen.links()) {
      for (const CollisionShape& s : l.collisions) {
        ++shapes;
        EXPECT_TRUE(s.colour_rgb.has_value()) << k << ", link " << l.name;
      }
    }
    EXPECT_GT(shapes, 20) << k;
  }
}

TEST(RobotModelTest, ThreeLinkForwardKinematicsMatchesHandComputation) {
  const RobotModel robot = RobotModel::LoadUrdf(kData / "three_link.urdf");
  const double s = 0.25, th = M_PI / 6, phi = 0.7;
  const Eigen::Vector3d q(s, th, phi);
  const std::vector<Pose> X = robot.ForwardKinematics(q);
  ASSERT_EQ(X.size(), robot.links().size());
  // carriage: origin (0.1, 0.2, 0.3) turned by Rz(90 deg), then s along its x, i.e. along +y of B.
  const Pose& X_BC = X[robot.LinkIndex("carriage")];
  // Tolerance: products of a few rotations with entries from rpy conversions, ~1e-16 each.
  const double tol = 1e-12;
  EXPECT_NEAR((X_BC.translation() - Eigen::Vector3d(0.1, 0.2 + s, 0.3)).norm(), 0, tol);
  EXPECT_NEAR((X_BC.linear() - Rz(M_PI / 2)).norm(), 0, tol);
  // arm: 0.5 up, turned Rx(90 deg), then the hinge angle about its z.
  const Pose& X_BA = X[robot.LinkIndex("arm")];
  EXPECT_NEAR((X_BA.translation() - Eigen::Vector3d(0.1, 0.2 + s, 0.8)).norm(), 0, tol);
  EXPECT_NEAR((X_BA.linear() - Rz(M_PI / 2) * Rx(M_PI / 2) * Rz(th)).norm(), 0, tol);
  // tool: 0.4 along the arm's x, which is (0, cos th, sin th) in B; the tool's z is +x of B.
  const Pose& X_BT = X[robot.LinkIndex("tool")];
  EXPECT_NEAR((X_BT.translation() -
               Eigen::Vector3d(0.1, 0.2 + s + 0.4 * std::cos(th), 0.8 + 0.4 * std::sin(th)))
                  .norm(),
              0, tol);
  EXPECT_NEAR((X_BT.linear().col(0) - Eigen::Vector3d(0, std::cos(th), std::sin(th))).norm(), 0,
              tol);
  EXPECT_NEAR((X_BT.linear().col(2) - Eigen::Vector3d(1, 0, 0)).norm(), 0, tol);
  // turntable: at (-0.5, 0, 0), turned by phi about z.
  const Pose& X_BU = X[robot.LinkIndex("turntable")];
  EXPECT_NEAR((X_BU.translation() - Eigen::Vector3d(-0.5, 0, 0)).norm(), 0, tol);
  EXPECT_NEAR((X_BU.linear() - Rz(phi)).norm(), 0, tol);
  EXPECT_TRUE(X[0].isApprox(Pose::Identity()));
}

TEST(RobotModelTest, ForwardKinematicsValidatesAndDoesNotAllocate) {
  const RobotModel robot = RobotModel::LoadUrdf(kStretch);
  EXPECT_THROW(robot.ForwardKinematics(Eigen::VectorXd::Zero(robot.num_positions() + 1)),
               std::invalid_argument);
  std::vector<Pose> X_BL;
  Eigen::VectorXd q = robot.ZeroPositions();
  robot.ForwardKinematics(q, &X_BL);  // sizes the vector
  ASSERT_EQ(X_BL.size(), robot.links().size());
  const long before = g_allocations.load();
  for (int i = 0; i < 100; ++i) {
    q[4] = 0.01 * i;
    robot.ForwardKinematics(q, &X_BL);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST(RobotModelTest, PlanarJoints) {
  const RobotModel robot = RobotModel::LoadUrdf(kData / "planar.urdf");
  ASSERT_EQ(robot.num_positions(), 4);
  const Joint& table = robot.joints()[robot.JointIndex("table")];
  EXPECT_EQ(table.type, JointType::kPlanar);
  EXPECT_EQ(table.num_positions(), 2);
  EXPECT_EQ(table.q_index, 0);
  EXPECT_EQ(table.lower, -2.0);
  EXPECT_EQ(table.upper, 2.0);
  EXPECT_EQ(table.max_velocity, 0.7);
  const Joint& wall = robot.joints()[robot.JointIndex("wall")];
  EXPECT_EQ(wall.q_index, 2);
  EXPECT_TRUE(std::isinf(wall.lower));  // planar without <limit>: unbounded

  Eigen::VectorXd q(4);
  q << 0.3, -0.4, 0.5, 0.6;
  const std::vector<Pose> X = robot.ForwardKinematics(q);
  // table: normal z, J turned by 90 deg about z at (1, 2, 0): J's x is +y of B, J's y is -x.
  const Pose& X_BP = X[robot.LinkIndex("puck")];
  EXPECT_NEAR((X_BP.translation() - Eigen::Vector3d(1 + 0.4, 2 + 0.3, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((X_BP.linear() - Rz(M_PI / 2)).norm(), 0, 1e-12);
  // wall: normal x; the shortest turn taking z onto x is Ry(90 deg), so the in-plane directions
  // are J's -z (first position) and J's y (second).
  const Pose& X_BM = X[robot.LinkIndex("magnet")];
  EXPECT_NEAR((X_BM.translation() - Eigen::Vector3d(0, 0.6, -0.5)).norm(), 0, 1e-12);
  EXPECT_TRUE(X_BM.linear().isApprox(Eigen::Matrix3d::Identity()));
  // Positions from a map cannot set a planar joint from one value.
  EXPECT_THROW(robot.PositionsFromMap({{"table", 0.1}}, q, "test"), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Meshes and package:// resolution.

TEST(RobotModelMeshTest, StlObjAndDaeBecomeConvexHulls) {
  const RobotModel robot = RobotModel::LoadUrdf(kData / "meshes.urdf");
  // STL unit cube scaled by (0.1, 0.2, 0.3): the 8 corners (+-0.05, +-0.1, +-0.15). Mesh text
  // has 6 digits; the hull is exact on them.
  const auto& stl = robot.links()[robot.LinkIndex("stl")].collisions;
  ASSERT_EQ(stl.size(), 1u);
  EXPECT_EQ(stl[0].kind, CollisionShape::Kind::kConvexHull);
  EXPECT_NEAR((stl[0].X_LS.translation() - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-15);
  ASSERT_EQ(stl[0].hull_vertices.size(), 8u);
  for (const Eigen::Vector3d& v : stl[0].hull_vertices) {
    EXPECT_NEAR(std::abs(v.x()), 0.05, 1e-12);
    EXPECT_NEAR(std::abs(v.y()), 0.1, 1e-12);
    EXPECT_NEAR(std::abs(v.z()), 0.15, 1e-12);
  }
  // OBJ cube with its centre on an inner face: the hull keeps only the corners.
  const auto& obj = robot.links()[robot.LinkIndex("obj")].collisions;
  ASSERT_EQ(obj.size(), 1u);
  ASSERT_EQ(obj[0].hull_vertices.size(), 8u);
  for (const Eigen::Vector3d& v : obj[0].hull_vertices) {
    EXPECT_NEAR(v.cwiseAbs().minCoeff(), 0.5, 1e-12);
  }
  // COLLADA in centimetres with z up: metres, axes unchanged (single-precision file values).
  const auto& dae = robot.links()[robot.LinkIndex("dae")].collisions;
  ASSERT_EQ(dae.size(), 1u);
  ASSERT_EQ(dae[0].hull_vertices.size(), 4u);
  std::vector<Eigen::Vector3d> expected = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.2, 0}, {0, 0, 0.3}};
  for (const Eigen::Vector3d& e : expected) {
    double nearest = 1e9;
    for (const Eigen::Vector3d& v : dae[0].hull_vertices)
      nearest = std::min(nearest, (v - e).norm());
    EXPECT_LT(nearest, 1e-6) << e.transpose();  // assimp reads COLLADA in float
  }
}

TEST(RobotModelMeshTest, PackageUrisResolveThroughSearchPaths) {
  // A URDF outside the test data: the package 'pkg' is found only through the search path.
  TempDir dir("whirl_robot_model_package");
  const fs::path urdf = dir.Write(
      "robot.urdf",
      "<robot name=\"r\"><link name=\"base\"><collision><geometry><mesh "
      "filename=\"package://pkg/meshes/cube.stl\" scale=\"2 2 2\"/></geometry></collision>"
      "</link></robot>");
  std::string e = LoadError(urdf);
  EXPECT_TRUE(Contains(e, "robot.urdf: link 'base', <collision> 0")) << e;
  EXPECT_TRUE(Contains(e, "package 'pkg'")) << e;
  EXPECT_TRUE(Contains(e, dir.path().string())) << e;  // the URDF's folder was searched

  // A folder holding the package, or the package folder itself.
  for (const fs::path& search : {kData, kData / "pkg"}) {
    const RobotModel robot = RobotModel::LoadUrdf(urdf, {kData / "meshes", search});
    const auto& shapes = robot.links()[0].collisions;
    ASSERT_EQ(shapes.size(), 1u) << search;
    ASSERT_EQ(shapes[0].hull_vertices.size(), 8u);
    EXPECT_NEAR(shapes[0].hull_vertices[0].cwiseAbs().maxCoeff(), 1.0, 1e-12);  // 0.5 * 2
  }

  // The package is found, the file in it is not.
  const fs::path missing = dir.Write(
      "missing.urdf",
      "<robot name=\"r\"><link name=\"base\"><collision><geometry><mesh "
      "filename=\"package://pkg/meshes/sphere.stl\"/></geometry></collision></link></robot>");
  e = LoadError(missing, {kData});
  EXPECT_TRUE(Contains(e, "missing.urdf")) << e;
  EXPECT_TRUE(Contains(e, "has no file meshes/sphere.stl")) << e;

  e = LoadError(dir.Write("http.urdf",
                          "<robot name=\"r\"><link name=\"base\"><collision><geometry><mesh "
                          "filename=\"http://example.com/a.stl\"/></geometry></collision></link>"
                          "</robot>"));
  EXPECT_TRUE(Contains(e, "URI scheme 'http'")) << e;
}

TEST(RobotModelMeshTest, HelloRobotStyleDescriptionLoads) {
  // package://pkg/... is found through the URDF's parent folder, named pkg, as in a ROS package.
  const RobotModel robot = RobotModel::LoadUrdf(kData / "pkg/urdf/hello_style.urdf");
  EXPECT_EQ(robot.links()[0].name, "base_link");
  // Two wheels, the lift, four arm joints and the wrist yaw.
  EXPECT_EQ(robot.num_positions(), 8);
  const auto& base = robot.links()[0].collisions;
  ASSERT_EQ(base.size(), 2u);
  EXPECT_EQ(base[0].kind, CollisionShape::Kind::kConvexHull);
  EXPECT_EQ(base[1].kind, CollisionShape::Kind::kSphere);
  for (const Eigen::Vector3d& v : base[0].hull_vertices) {
    EXPECT_NEAR(std::abs(v.x()), 0.345 / 2, 1e-12);
    EXPECT_NEAR(std::abs(v.z()), 0.171 / 2, 1e-12);
  }
  // velocity="0" reads as "not given".
  EXPECT_TRUE(std::isinf(robot.joints()[robot.JointIndex("joint_left_wheel")].max_velocity));
  // Each of the four arm joints moves the wrist by its own value along -y: 4 x 0.13 = 0.52 m.
  Eigen::VectorXd q = robot.ZeroPositions();
  const int wrist = robot.LinkIndex("link_wrist_yaw");
  const Eigen::Vector3d p0 = robot.ForwardKinematics(q)[wrist].translation();
  for (const char* name : {"joint_arm_l3", "joint_arm_l2", "joint_arm_l1", "joint_arm_l0"}) {
    q[robot.joints()[robot.JointIndex(name)].q_index] = 0.13;
  }
  const Eigen::Vector3d p1 = robot.ForwardKinematics(q)[wrist].translation();
  EXPECT_NEAR((p1 - p0 - Eigen::Vector3d(0, -0.52, 0)).norm(), 0, 1e-12);
  // The turned mast frame and its turned-back lift joint: the lift moves straight up.
  q[robot.joints()[robot.JointIndex("joint_lift")].q_index] = 0.5;
  const Eigen::Vector3d p2 = robot.ForwardKinematics(q)[wrist].translation();
  // rpy given to 1e-16; both turns cancel to ~1e-16 * 1 m.
  EXPECT_NEAR((p2 - p1 - Eigen::Vector3d(0, 0, 0.5)).norm(), 0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// The shipped Stretch (assets/stretch/stretch.urdf; its numbers: assets/stretch/README.md,
// "Where each number comes from", and docs/notation.md, "The Stretch's joints and speeds").

class StretchTest : public ::testing::Test {
 protected:
  RobotModel robot_ = RobotModel::LoadUrdf(kStretch);
  int Q(const std::string& joint) const {
    return robot_.joints()[robot_.JointIndex(joint)].q_index;
  }
  Pose PoseOf(const Eigen::VectorXd& q, const std::string& link) const {
    return robot_.ForwardKinematics(q)[robot_.LinkIndex(link)];
  }
  // The direction the gripper points, in B: -y of the grasp-centre frame.
  Eigen::Vector3d Pointing(const Eigen::VectorXd& q) const {
    return -PoseOf(q, "link_grasp_center").linear().col(1);
  }
};

TEST_F(StretchTest, JointsLimitsAndSpeeds) {
  EXPECT_EQ(robot_.name(), "stretch");
  EXPECT_EQ(robot_.links()[0].name, "base_frame");
  ASSERT_EQ(robot_.num_positions(), 7);
  // q order: the movable joints in topological (file) order.
  const std::vector<std::string> order = {
      "translate_mobile_base", "rotate_mobile_base", "joint_lift",      "joint_arm",
      "joint_wrist_yaw",       "joint_wrist_pitch",  "joint_wrist_roll"};
  for (size_t k = 0; k < order.size(); ++k) EXPECT_EQ(Q(order[k]), static_cast<int>(k)) << order[k];
  struct Expected {
    const char* name;
    JointType type;
    double lower, upper, max_velocity;
  };
  const double inf = std::numeric_limits<double>::infinity();
  for (const Expected& e :
       std::vector<Expected>{{"translate_mobile_base", JointType::kPrismatic, -10, 10, 0.3},
                             {"rotate_mobile_base", JointType::kContinuous, -inf, inf, 1.0},
                             {"joint_lift", JointType::kPrismatic, 0, 1.10, 0.15},
                             {"joint_arm", JointType::kPrismatic, 0, 0.52, 0.4},
                             {"joint_wrist_yaw", JointType::kRevolute, -1.75, 4.0, 6.0},
                             {"joint_wrist_pitch", JointType::kRevolute, -1.57, 0.56, 3.0},
                             {"joint_wrist_roll", JointType::kRevolute, -3.14, 3.14, 4.5}}) {
    const Joint& j = robot_.joints()[robot_.JointIndex(e.name)];
    EXPECT_EQ(j.type, e.type) << e.name;
    EXPECT_EQ(j.lower, e.lower) << e.name;
    EXPECT_EQ(j.upper, e.upper) << e.name;
    EXPECT_EQ(j.max_velocity, e.max_velocity) << e.name;
  }
  EXPECT_EQ(robot_.ZeroPositions(), Eigen::VectorXd::Zero(7));
}

TEST_F(StretchTest, GraspCentreAtZeroFromThePublishedGeometry) {
  const Eigen::VectorXd q = robot_.ZeroPositions();
  // Lift carriage: mast at (-0.067, 0.135, 0.0284) on the base, joint_lift 0.037 back and 0.167
  // up the mast (published: assets/stretch/README.md, "Where each number comes from").
  const Eigen::Vector3d p_lift(-0.067 - 0.037, 0.135, 0.0284 + 0.167);
  EXPECT_NEAR((PoseOf(q, "link_lift").translation() - p_lift).norm(), 0, 1e-12);
  // Outer tube's end: (-0.03, -0.27, 0.025) from the carriage (assumed, the same README). The
  // wrist hangs under the arm as in Hello Robot's official SE3 dex-wrist description, its origins
  // read in B (the same README): the yaw joint 0.083 to +x and 0.03075 down from the tube's end;
  // the pitch joint 0.0305 further down; the roll joint 0.018858 out and 0.024 down; the grasp
  // centre 0.251 out. "Out" is -y at zero wrist angles.
  const Eigen::Vector3d p_tip = p_lift + Eigen::Vector3d(-0.03, -0.27, 0.025);
  const Eigen::Vector3d p_yaw = p_tip + Eigen::Vector3d(0.083, 0, -0.03075);
  const Eigen::Vector3d p_pitch = p_yaw + Eigen::Vector3d(0, 0, -0.0305);
  const Eigen::Vector3d p_roll = p_pitch + Eigen::Vector3d(0, -0.018858, -0.024);
  const Eigen::Vector3d p_G = p_roll + Eigen::Vector3d(0, -0.251, 0);
  // Sums of a few decimals: 1e-12 m.
  EXPECT_NEAR((PoseOf(q, "link_wrist_yaw").translation() - p_yaw).norm(), 0, 1e-12);
  EXPECT_NEAR((PoseOf(q, "link_wrist_pitch").translation() - p_pitch).norm(), 0, 1e-12);
  EXPECT_NEAR((PoseOf(q, "link_gripper").translation() - p_roll).norm(), 0, 1e-12);
  EXPECT_NEAR((PoseOf(q, "link_grasp_center").translation() - p_G).norm(), 0, 1e-12);
  EXPECT_NEAR((p_G - Eigen::Vector3d(-0.051, -0.404858, 0.13515)).norm(), 0, 1e-12);
  // Neutral orientation: pointing along -y of B, fingers side by side along x.
  EXPECT_TRUE(PoseOf(q, "link_grasp_center").linear().isApprox(Eigen::Matrix3d::Identity()));
}

TEST_F(StretchTest, PrismaticJointsMoveTheGraspCentreExactly) {
  const Eigen::VectorXd q0 = robot_.ZeroPositions();
  const Eigen::Vector3d p0 = PoseOf(q0, "link_grasp_center").translation();
  // Tolerance: one addition of the joint value to coordinates of ~1 m, a few ulps.
  const double tol = 1e-12;
  for (double lift : {0.3, 1.1}) {
    Eigen::VectorXd q = q0;
    q[Q("joint_lift")] = lift;
    EXPECT_NEAR(
        (PoseOf(q, "link_grasp_center").translation() - p0 - Eigen::Vector3d(0, 0, lift)).norm(), 0,
        tol);
  }
  for (double arm : {0.2, 0.52}) {
    Eigen::VectorXd q = q0;
    q[Q("joint_arm")] = arm;
    EXPECT_NEAR(
        (PoseOf(q, "link_grasp_center").translation() - p0 - Eigen::Vector3d(0, -arm, 0)).norm(), 0,
        tol);
  }
  Eigen::VectorXd q = q0;
  q[Q("translate_mobile_base")] = 0.4;
  EXPECT_NEAR(
      (PoseOf(q, "link_grasp_center").translation() - p0 - Eigen::Vector3d(0.4, 0, 0)).norm(), 0,
      tol);
  // Turning the base by 90 deg turns everything about B's z: (x, y) -> (-y, x).
  q = q0;
  q[Q("rotate_mobile_base")] = M_PI / 2;
  EXPECT_NEAR(
      (PoseOf(q, "link_grasp_center").translation() - Eigen::Vector3d(-p0.y(), p0.x(), p0.z()))
          .norm(),
      0, tol);
}

TEST_F(StretchTest, WristSignConventions) {
  const Eigen::VectorXd q0 = robot_.ZeroPositions();
  // Rotations of unit vectors through a few joints: 1e-12.
  const double tol = 1e-12;
  EXPECT_NEAR((Pointing(q0) - Eigen::Vector3d(0, -1, 0)).norm(), 0, tol);
  Eigen::VectorXd q = q0;
  q[Q("joint_wrist_yaw")] = M_PI / 2;  // positive yaw: about +z of B, from -y to +x
  EXPECT_NEAR((Pointing(q) - Eigen::Vector3d(1, 0, 0)).norm(), 0, tol);
  q = q0;
  q[Q("joint_wrist_pitch")] = -M_PI / 2;  // negative pitch: fingertips down
  EXPECT_NEAR((Pointing(q) - Eigen::Vector3d(0, 0, -1)).norm(), 0, tol);
  q[Q("joint_wrist_pitch")] = 0.5;  // positive: up
  EXPECT_NEAR((Pointing(q) - Eigen::Vector3d(0, -std::cos(0.5), std::sin(0.5))).norm(), 0, tol);
  q = q0;
  q[Q("joint_wrist_roll")] = M_PI / 2;  // right-handed about the pointing axis (-y)
  EXPECT_NEAR((Pointing(q) - Eigen::Vector3d(0, -1, 0)).norm(), 0, tol);
  const Eigen::Vector3d x_G = PoseOf(q, "link_grasp_center").linear().col(0);
  EXPECT_NEAR((x_G - Eigen::Vector3d(0, 0, 1)).norm(), 0,
              tol);  // the fingers now one above the other
  // Rolling and pitching turn about axes through the roll and pitch joints: the grasp centre
  // stays 0.251 m from the roll joint, and the roll joint |(0.018858, 0.024)| from the pitch joint.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 200; ++i) {
    q = q0;
    q[Q("rotate_mobile_base")] = -M_PI + 2 * M_PI * U(rng);
    q[Q("joint_wrist_yaw")] = -1.75 + 5.75 * U(rng);
    q[Q("joint_wrist_pitch")] = -1.57 + 2.13 * U(rng);
    q[Q("joint_wrist_roll")] = -3.14 + 6.28 * U(rng);
    const Pose X_BG = PoseOf(q, "link_grasp_center");
    const Eigen::Matrix3d R = Rz(q[Q("rotate_mobile_base")] + q[Q("joint_wrist_yaw")]) *
                              Rx(-q[Q("joint_wrist_pitch")]) * Ry(-q[Q("joint_wrist_roll")]);
    EXPECT_NEAR((X_BG.linear() - R).norm(), 0, tol);
    const Pose X_BR = PoseOf(q, "link_gripper");
    EXPECT_NEAR(
        (X_BG.translation() - X_BR.translation() - 0.251 * R * -Eigen::Vector3d::UnitY()).norm(), 0,
        tol);
    EXPECT_NEAR((X_BR.translation() - PoseOf(q, "link_wrist_pitch").translation()).norm(),
                std::hypot(0.018858, 0.024), tol);
    // Poses stay rigid: X * X^-1 == I.
    EXPECT_TRUE((X_BG * X_BG.inverse()).isApprox(Pose::Identity(), 1e-12));
  }
}

TEST_F(StretchTest, Adjacency) {
  auto adjacent = [this](const char* a, const char* b) {
    const bool ab = robot_.AreAdjacent(robot_.LinkIndex(a), robot_.LinkIndex(b));
    EXPECT_EQ(ab, robot_.AreAdjacent(robot_.LinkIndex(b), robot_.LinkIndex(a))) << a << " " << b;
    return ab;
  };
  EXPECT_TRUE(adjacent("base_link", "link_mast"));        // fixed parent-child
  EXPECT_TRUE(adjacent("link_mast", "link_lift"));        // through joint_lift
  EXPECT_TRUE(adjacent("link_arm_l4", "link_arm_l0"));    // through joint_arm
  EXPECT_TRUE(adjacent("link_left_wheel", "link_mast"));  // both fixed to base_link
  EXPECT_TRUE(adjacent("link_gripper_finger_left", "link_gripper_finger_right"));
  EXPECT_TRUE(adjacent("link_gripper", "link_grasp_center"));
  EXPECT_FALSE(adjacent("base_link", "link_lift"));
  EXPECT_FALSE(adjacent("link_mast", "link_arm_l4"));
  EXPECT_FALSE(adjacent("link_arm_l0", "link_wrist_pitch"));
  EXPECT_FALSE(adjacent("link_wrist_yaw", "link_gripper"));
  EXPECT_THROW(robot_.AreAdjacent(0, static_cast<int>(robot_.links().size())),
               std::invalid_argument);
}

// Self-collision of the shipped model, through the screen itself: stretch_self_collision_test.cc.

// ---------------------------------------------------------------------------------------------
// joints.yaml and PositionsFromMap.

TEST(JointsYamlTest, ReadsAMapping) {
  TempDir dir("whirl_joints_yaml");
  const auto joints = LoadJointsYaml(dir.Write("joints.yaml", "joint_lift: 0.6\njoint_arm: 0.1\n"));
  ASSERT_EQ(joints.size(), 2u);
  EXPECT_EQ(joints.at("joint_lift"), 0.6);
  EXPECT_EQ(joints.at("joint_arm"), 0.1);
  EXPECT_TRUE(LoadJointsYaml(dir.Write("empty.yaml", "")).empty());
}

TEST(JointsYamlTest, ErrorsNameTheFileAndEntry) {
  TempDir dir("whirl_joints_yaml_errors");
  auto error = [&](const std::string& name, const std::string& text) {
    try {
      LoadJointsYaml(text.empty() ? dir.path() / name : dir.Write(name, text));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string e = error("absent.yaml", "");
  EXPECT_TRUE(Contains(e, "absent.yaml: file not found")) << e;
  e = error("list.yaml", "- joint_lift\n- 0.6\n");
  EXPECT_TRUE(Contains(e, "list.yaml: not a YAML mapping")) << e;
  e = error("word.yaml", "joint_lift: 0.6\njoint_arm: far\n");
  EXPECT_TRUE(Contains(e, "word.yaml:2: entry 'joint_arm' is 'far', not a number")) << e;
  e = error("nested.yaml", "joint_lift: {value: 0.6}\n");
  EXPECT_TRUE(Contains(e, "nested.yaml:1: entry 'joint_lift' must be a number")) << e;
  e = error("twice.yaml", "joint_lift: 0.6\njoint_lift: 0.7\n");
  EXPECT_TRUE(Contains(e, "twice.yaml:2: entry 'joint_lift' appears twice")) << e;
  e = error("nan.yaml", "joint_lift: .nan\n");
  EXPECT_TRUE(Contains(e, "nan.yaml:1: entry 'joint_lift' is not finite")) << e;
  e = error("broken.yaml", "joint_lift: [0.6\n");
  EXPECT_TRUE(Contains(e, "broken.yaml: invalid YAML")) << e;
}

TEST_F(StretchTest, PositionsFromMap) {
  const Eigen::VectorXd start = robot_.ZeroPositions();
  const Eigen::VectorXd q = robot_.PositionsFromMap(
      {{"joint_lift", 0.6}, {"joint_wrist_yaw", -1.0}}, start, "joints.yaml");
  Eigen::VectorXd expected = start;
  expected[Q("joint_lift")] = 0.6;
  expected[Q("joint_wrist_yaw")] = -1.0;
  EXPECT_EQ(q, expected);

  auto error = [&](const std::map<std::string, double>& m, const Eigen::VectorXd& s) {
    try {
      robot_.PositionsFromMap(m, s, "joints.yaml");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::string e = error({{"joint_lfit", 0.6}}, start);
  EXPECT_TRUE(Contains(e, "joints.yaml: joint 'joint_lfit' is not in robot 'stretch'")) << e;
  EXPECT_TRUE(Contains(e, "closest first: joint_lift")) << e;
  e = error({{"joint_lift", 1.3}}, start);
  EXPECT_TRUE(
      Contains(e, "joints.yaml: joint 'joint_lift' = 1.3 m is outside its limits [0, 1.1] m"))
      << e;
  e = error({{"joint_wrist_pitch", -2}}, start);
  EXPECT_TRUE(Contains(e, "'joint_wrist_pitch' = -2 rad is outside its limits [-1.57, 0.56] rad"))
      << e;
  e = error({{"joint_mast", 0.0}}, start);
  EXPECT_TRUE(Contains(e, "joint 'joint_mast' is fixed")) << e;
  e = error({{"joint_lift", NAN}}, start);
  EXPECT_TRUE(Contains(e, "non-finite")) << e;
  e = error({}, Eigen::VectorXd::Zero(3));
  EXPECT_TRUE(Contains(e, "start configuration has 3 positions")) << e;
}

}  // namespace
}  // namespace whirl::twin
