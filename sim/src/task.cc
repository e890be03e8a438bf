#include "whirl/common/yaml_file.h"
#include "whirl/sim/task.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "whirl/common/pose.h"

namespace whirl::sim {
namespace {

namespace fs = std::filesystem;

// A robot base "on the floor": B's origin within 1 mm of z_W = 0 and its z axis within 0.01 rad
// of W's (a quaternion written to 6 decimals is off by ~1e-6 rad).
constexpr double kFloorTolerance_m = 1e-3;
constexpr double kUprightTolerance_rad = 0.01;
// A joint axis counts as vertical or horizontal within 5 degrees (a kitchen that is not level
// by more than that is not a kitchen).
const double kAxisTolerance_rad = 5.0 * M_PI / 180.0;
// The handle's origin may lie this far outside its collision geometry (a frame rounded to 1 mm).
constexpr double kHandleOnGeometry_m = 5e-3;
// IsSuccess at exactly SuccessPosition: start + d - start may differ from d by rounding.
constexpr double kSuccessRounding = 1e-9;

const std::set<std::string> kFields = {
    "description",  "type",    "split", "kitchen", "robot",  "object_joint",  "handle_link", "goal",
    "object_start", "success", "X_WB",  "X_BC",    "camera", "start_posture", "demo"};

std::string FormatNumber(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

const char* Unit(const twin::Joint& j) { return j.type == twin::JointType::kPrismatic ? "m" : "rad"; }

const char* TypeName(twin::JointType type) {
  switch (type) {
    case twin::JointType::kFixed:
      return "fixed";
    case twin::JointType::kPrismatic:
      return "prismatic";
    case twin::JointType::kRevolute:
      return "revolute";
    case twin::JointType::kContinuous:
      return "continuous";
    case twin::JointType::kPlanar:
      return "planar";
  }
  return "unknown";
}

// Reads fields of one task file; every message starts with the file and names the field.
struct Reader : YamlFields {
  using YamlFields::YamlFields;
  YAML::Node Require(const YAML::Node& map, const std::string& key,
                     const std::string& field) const {
    const YAML::Node v = map[key];
    if (!v) throw std::invalid_argument(file() + ": missing field '" + field + "'");
    return v;
  }
  Eigen::VectorXd Numbers(const YAML::Node& v, const std::string& field, int n) const {
    const std::vector<double> x = YamlFields::Numbers(v, field, n);
    return Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  }
  void OnlyKeys(const YAML::Node& map, const std::string& field,
                const std::set<std::string>& keys) const {
    for (const auto& kv : map) {
      const std::string k = Key(kv.first, field);
      if (!keys.count(k)) {
        std::string names;
        for (const std::string& name : keys) names += (names.empty() ? "" : ", ") + name;
        Unknown(field.empty() ? k : field + "." + k, names);
      }
    }
  }
  Pose ReadPose(const YAML::Node& root, const std::string& field) const {
    const YAML::Node v = Require(root, field, field);
    RequireMap(v, field);
    OnlyKeys(v, field, {"translation", "quaternion_xyzw"});
    const Eigen::Vector3d t =
        Numbers(Require(v, "translation", field + ".translation"), field + ".translation", 3);
    const Eigen::Vector4d q = Numbers(Require(v, "quaternion_xyzw", field + ".quaternion_xyzw"),
                                      field + ".quaternion_xyzw", 4);
    return MakePose(t, q, file() + ": field '" + field + "'");
  }
};

TaskType ReadType(const Reader& r, const YAML::Node& v) {
  const std::string s = r.String(v, "type");
  if (s == "drawer") return TaskType::kDrawer;
  if (s == "door") return TaskType::kDoor;
  if (s == "dishwasher") return TaskType::kDishwasher;
  r.Fail("type", "is '" + s + "', an unknown task type (drawer, door or dishwasher)");
}

TaskSplit ParseSplit(const std::string& s, const std::string& where) {
  if (s == "train") return TaskSplit::kTrain;
  if (s == "test") return TaskSplit::kTest;
  throw std::invalid_argument(where + "is '" + s + "', an unknown split (train or test)");
}

calibration::CameraModel ReadInlineCamera(const Reader& r, const YAML::Node& v) {
  r.OnlyKeys(v, "camera",
             {"width", "height", "fx", "fy", "cx", "cy", "distortion_model", "distortion"});
  auto integer = [&](const char* key) {
    const std::string field = std::string("camera.") + key;
    const double x = r.Number(r.Require(v, key, field), field);
    if (x != std::floor(x) || x < 1 || x > 1e5)
      r.Fail(field, "must be a positive whole number of pixels");
    return static_cast<int>(x);
  };
  auto number = [&](const char* key) {
    const std::string field = std::string("camera.") + key;
    return r.Number(r.Require(v, key, field), field);
  };
  calibration::CameraModel camera;
  camera.width_px = integer("width");
  camera.height_px = integer("height");
  camera.fx_px = number("fx");
  camera.fy_px = number("fy");
  camera.cx_px = number("cx");
  camera.cy_px = number("cy");
  const std::string model = r.String(r.Require(v, "distortion_model", "camera.distortion_model"),
                                     "camera.distortion_model");
  if (model != "plumb_bob") {
    r.Fail("camera.distortion_model",
           "is '" + model + "'; whirl reads 'plumb_bob' (Brown-Conrady: k1, k2, p1, p2, k3)");
  }
  const Eigen::VectorXd d =
      r.Numbers(r.Require(v, "distortion", "camera.distortion"), "camera.distortion", 5);
  for (int i = 0; i < 5; ++i) camera.distortion[i] = d[i];
  std::string why;
  if (!camera.IsValid(&why)) r.Fail("camera", "is not a valid camera: " + why);
  return camera;
}

// True when `link` lies below `joint` in the kitchen's tree (moves with it).
bool MovesWith(const twin::RobotModel& model, int link, int joint) {
  for (int l = link; l >= 0;) {
    const int j = model.links()[l].parent_joint;
    if (j < 0) return false;
    if (j == joint) return true;
    l = model.joints()[j].parent_link;
  }
  return false;
}

// Distance (m) of the link origin outside a shape's (bounding) geometry; 0 inside.
double OriginOutside(const twin::CollisionShape& s) {
  const Eigen::Vector3d p_S = s.X_LS.inverse() * Eigen::Vector3d::Zero();
  switch (s.kind) {
    case twin::CollisionShape::Kind::kBox:
      return (p_S.cwiseAbs() - 0.5 * s.size).cwiseMax(0.0).norm();
    case twin::CollisionShape::Kind::kSphere:
      return std::max(0.0, p_S.norm() - s.size[0]);
    case twin::CollisionShape::Kind::kCylinder: {
      const double radial = std::max(0.0, p_S.head<2>().norm() - s.size[0]);
      const double axial = std::max(0.0, std::abs(p_S.z()) - 0.5 * s.size[1]);
      return std::hypot(radial, axial);
    }
    case twin::CollisionShape::Kind::kConvexHull: {
      if (s.hull_vertices.empty()) return std::numeric_limits<double>::infinity();
      Eigen::AlignedBox3d box;
      for (const Eigen::Vector3d& v : s.hull_vertices) box.extend(v);
      return std::sqrt(box.squaredExteriorDistance(p_S));
    }
  }
  return std::numeric_limits<double>::infinity();
}

std::string MovableJoints(const twin::RobotModel& model) {
  std::string names;
  for (const twin::Joint& j : model.joints()) {
    if (j.type == twin::JointType::kPrismatic || j.type == twin::JointType::kRevolute) {
      names += (names.empty() ? "" : ", ") + j.name;
    }
  }
  return names.empty() ? "none" : names;
}

// The kitchen, its object joint and handle: the joint's index in the kitchen.
int ReadKitchen(const YAML::Node& root, const Reader& r, Task& task) {
  task.kitchen_urdf = r.ResolvePath(r.Require(root, "kitchen", "kitchen"), "kitchen");
  try {
    task.kitchen = twin::RobotModel::LoadUrdf(task.kitchen_urdf);
  } catch (const std::invalid_argument& e) {
    r.Fail("kitchen", std::string("does not load: ") + e.what());
  }
  const twin::RobotModel& kitchen = task.kitchen;
  const std::string kitchen_name =
      "kitchen '" + kitchen.name() + "' (" + task.kitchen_urdf.string() + ")";
  task.object_joint = r.String(r.Require(root, "object_joint", "object_joint"), "object_joint");
  if (!kitchen.HasJoint(task.object_joint)) {
    r.Fail("object_joint",
           "is '" + task.object_joint + "', which is not a joint of " + kitchen_name +
               " (its prismatic and revolute joints: " + MovableJoints(kitchen) + ")");
  }
  const int joint_index = kitchen.JointIndex(task.object_joint);
  const twin::Joint& joint = kitchen.joints()[joint_index];
  if (joint.type != twin::JointType::kPrismatic && joint.type != twin::JointType::kRevolute) {
    r.Fail("object_joint",
           "'" + joint.name + "' is a " + TypeName(joint.type) +
               " joint; a task operates a prismatic or revolute joint (with limits)");
  }
  const twin::JointType wanted =
      task.type == TaskType::kDrawer ? twin::JointType::kPrismatic : twin::JointType::kRevolute;
  if (joint.type != wanted) {
    r.Fail("object_joint", "'" + joint.name + "' is " + TypeName(joint.type) + "; a " +
                               ToString(task.type) + " task needs a " + TypeName(wanted) +
                               " joint");
  }
  task.handle_link = r.String(r.Require(root, "handle_link", "handle_link"), "handle_link");
  int handle = -1;
  try {
    handle = kitchen.LinkIndex(task.handle_link);
  } catch (const std::invalid_argument&) {
    r.Fail("handle_link", "is '" + task.handle_link + "', which is not a link of " + kitchen_name);
  }
  if (!MovesWith(kitchen, handle, joint_index)) {
    r.Fail("handle_link", "'" + task.handle_link + "' does not move with the object joint '" +
                              joint.name + "' (it is not below the joint's child link '" +
                              kitchen.links()[joint.child_link].name + "')");
  }
  const auto& shapes = kitchen.links()[handle].collisions;
  double outside = std::numeric_limits<double>::infinity();
  for (const twin::CollisionShape& s : shapes) outside = std::min(outside, OriginOutside(s));
  if (shapes.empty()) {
    r.Fail("handle_link",
           "'" + task.handle_link + "' has no <collision>; a handle needs one to be grasped");
  }
  if (outside > kHandleOnGeometry_m) {
    r.Fail("handle_link", "'" + task.handle_link + "': its origin (the grasp point) lies " +
                              FormatNumber(outside * 1000) +
                              " mm outside its collision geometry; put the link's origin at the "
                              "middle of the part the hand closes on");
  }

  return joint_index;
}

// Goal, start and success.
void ReadGoal(const YAML::Node& root, const Reader& r, const twin::Joint& joint, Task& task) {
  const std::string goal = r.String(r.Require(root, "goal", "goal"), "goal");
  if (goal == "open")
    task.goal = TaskGoal::kOpen;
  else if (goal == "close")
    task.goal = TaskGoal::kClose;
  else
    r.Fail("goal", "is '" + goal + "', an unknown goal (open or close)");
  std::string limits = "[";  // appended, not "[" + ...: GCC 12's -Wrestrict false positive
  limits += FormatNumber(joint.lower) + ", " + FormatNumber(joint.upper) + "] " + Unit(joint);
  task.object_start = task.goal == TaskGoal::kOpen ? joint.lower : joint.upper;
  if (root["object_start"]) {
    task.object_start = r.Number(root["object_start"], "object_start");
    if (task.object_start < joint.lower || task.object_start > joint.upper) {
      r.Fail("object_start", "= " + FormatNumber(task.object_start) + " " + Unit(joint) +
                                 " is outside the limits of '" + joint.name + "', " + limits);
    }
  }
  const YAML::Node success = r.Require(root, "success", "success");
  r.RequireMap(success, "success");
  r.OnlyKeys(success, "success", {"joint_displacement_min"});
  task.success.joint_displacement_min =
      r.Number(r.Require(success, "joint_displacement_min", "success.joint_displacement_min"),
               "success.joint_displacement_min");
  if (!(task.success.joint_displacement_min > 0)) {
    r.Fail("success.joint_displacement_min", "must be > 0 (" + std::string(Unit(joint)) + ")");
  }
  const double reached = SuccessPosition(task);
  if (reached < joint.lower || reached > joint.upper) {
    r.Fail("success.joint_displacement_min",
           "= " + FormatNumber(task.success.joint_displacement_min) + " " + Unit(joint) +
               " from object_start " + FormatNumber(task.object_start) + " would take '" +
               joint.name + "' to " + FormatNumber(reached) + " " + Unit(joint) +
               ", outside its limits " + limits);
  }
}

// The joint's axis in W, at the start: drawers slide and dishwashers turn about horizontal
// axes, doors about vertical ones.
void CheckAxis(const Reader& r, const twin::Joint& joint, const Task& task) {
  const twin::RobotModel& kitchen = task.kitchen;
  const std::vector<Pose> X_WL =
      kitchen.ForwardKinematics(KitchenPositions(task, task.object_start));
  const Eigen::Vector3d axis_W = X_WL[joint.child_link].linear() * joint.axis;
  const double tilt = std::acos(std::min(1.0, std::abs(axis_W.z())));  // from vertical
  const bool vertical = tilt <= kAxisTolerance_rad;
  const bool horizontal = std::abs(M_PI / 2 - tilt) <= kAxisTolerance_rad;
  const bool wants_vertical = task.type == TaskType::kDoor;
  if (wants_vertical ? !vertical : !horizontal) {
    r.Fail("object_joint", "'" + joint.name + "' has its axis " +
                               FormatNumber(tilt * 180 / M_PI) +
                               " degrees from the vertical of W; a " + ToString(task.type) +
                               (task.type == TaskType::kDrawer ? " slides along a horizontal axis"
                                : wants_vertical               ? " turns about a vertical axis"
                                                 : " turns about a horizontal axis") +
                               " (within 5 degrees)");
  }
}

// Where the robot and the camera are.
void ReadPlacement(const YAML::Node& root, const Reader& r, Task& task) {
  task.X_WB = r.ReadPose(root, "X_WB");
  if (std::abs(task.X_WB.translation().z()) > kFloorTolerance_m ||
      std::acos(std::min(1.0, task.X_WB.linear()(2, 2))) > kUprightTolerance_rad) {
    r.Fail("X_WB",
           "puts the robot base off the floor of W: B's origin must be at z = 0 and its "
           "z axis vertical (a rotation about z only)");
  }
  task.X_BC = r.ReadPose(root, "X_BC");
  const YAML::Node camera = r.Require(root, "camera", "camera");
  if (camera.IsScalar()) {
    task.camera_file = r.ResolvePath(camera, "camera");
    try {
      task.camera = calibration::LoadCameraYaml(task.camera_file);
    } catch (const std::invalid_argument& e) {
      r.Fail("camera", std::string("does not load: ") + e.what());
    }
  } else if (camera.IsMap()) {
    task.camera = ReadInlineCamera(r, camera);
  } else {
    r.Fail("camera", "must be a path to a camera_info YAML or a mapping of intrinsics");
  }

}

// The robot (loaded once per file in `robot_cache` unless given) and its start posture.
void ReadStartPosture(const YAML::Node& root, const Reader& r, const twin::RobotModel* given_robot,
                      std::map<std::string, twin::RobotModel>* robot_cache, Task& task) {
  const std::string file = task.file.string();
  task.robot_urdf = r.ResolvePath(r.Require(root, "robot", "robot"), "robot");
  const twin::RobotModel* robot = given_robot;
  if (robot == nullptr) {
    const std::string key = fs::weakly_canonical(task.robot_urdf).string();
    auto it = robot_cache->find(key);
    if (it == robot_cache->end()) {
      try {
        it = robot_cache->emplace(key, twin::RobotModel::LoadUrdf(task.robot_urdf)).first;
      } catch (const std::invalid_argument& e) {
        r.Fail("robot", std::string("does not load: ") + e.what());
      }
    }
    robot = &it->second;
  }
  const YAML::Node posture = r.Require(root, "start_posture", "start_posture");
  if (!posture.IsMap()) {
    r.Fail("start_posture", "must be a mapping from joint name to position (m or rad)");
  }
  for (const auto& kv : posture) {
    const std::string name = r.Key(kv.first, "start_posture");
    const double value = r.Number(kv.second, "start_posture." + name);
    if (!task.start_posture.emplace(name, value).second)
      r.Fail("start_posture." + name, "appears twice");
    if ((name == "translate_mobile_base" || name == "rotate_mobile_base") && value != 0.0) {
      r.Fail("start_posture." + name,
             "= " + FormatNumber(value) +
                 ": B is where the base stands when the episode starts, so the base joints start "
                 "at 0; move the robot with X_WB instead");
    }
  }
  robot->PositionsFromMap(task.start_posture, robot->ZeroPositions(),
                          file + ": field 'start_posture'");

}

// The simulated demonstration (optional).
void ReadDemo(const YAML::Node& root, const Reader& r, Task& task) {
  if (const YAML::Node demo = root["demo"]) {
    r.RequireMap(demo, "demo");
    r.OnlyKeys(demo, "demo", {"hand", "duration_s", "seed"});
    if (demo["hand"]) {
      task.demo.hand = r.String(demo["hand"], "demo.hand");
      if (task.demo.hand != "R" && task.demo.hand != "L") {
        r.Fail("demo.hand", "is '" + task.demo.hand + "'; the hand is R or L (100DOH's side)");
      }
    }
    if (demo["duration_s"]) {
      task.demo.duration_s = r.Number(demo["duration_s"], "demo.duration_s");
      if (!(task.demo.duration_s > 0)) r.Fail("demo.duration_s", "must be > 0 (s)");
    }
    if (demo["seed"]) {
      const YAML::Node seed = demo["seed"];
      const std::string s = seed.IsScalar() ? seed.Scalar() : "";
      if (s.empty() || s.size() > 19 ||
          !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        r.Fail("demo.seed", "must be a whole number >= 0");
      }
      task.demo.seed = std::stoull(s);
    }
  }
}

Task Load(const fs::path& path, const twin::RobotModel* given_robot,
          std::map<std::string, twin::RobotModel>* robot_cache) {
  const std::string file = path.string();
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw std::invalid_argument(file + ": is a folder, not a task file");
  const YAML::Node root = LoadYamlDocument(path);
  const Reader r(file);
  if (!root.IsMap())
    throw std::invalid_argument(file + ": not a task file (a YAML mapping of fields)");
  r.OnlyKeys(root, "", kFields);

  Task task;
  task.file = path;
  task.name = path.stem().string();
  if (root["description"]) task.description = r.String(root["description"], "description");
  task.type = ReadType(r, r.Require(root, "type", "type"));
  task.split =
      ParseSplit(r.String(r.Require(root, "split", "split"), "split"), file + ": field 'split' ");

  const int joint_index = ReadKitchen(root, r, task);
  const twin::Joint& joint = task.kitchen.joints()[joint_index];
  ReadGoal(root, r, joint, task);
  CheckAxis(r, joint, task);
  ReadPlacement(root, r, task);
  ReadStartPosture(root, r, given_robot, robot_cache, task);
  ReadDemo(root, r, task);
  return task;
}

}  // namespace

const char* ToString(TaskType type) {
  switch (type) {
    case TaskType::kDrawer:
      return "drawer";
    case TaskType::kDoor:
      return "door";
    case TaskType::kDishwasher:
      return "dishwasher";
  }
  return "unknown";
}

const char* ToString(TaskGoal goal) { return goal == TaskGoal::kOpen ? "open" : "close"; }

const char* ToString(TaskSplit split) { return split == TaskSplit::kTrain ? "train" : "test"; }

Task LoadTaskYaml(const fs::path& path) {
  std::map<std::string, twin::RobotModel> cache;
  return Load(path, nullptr, &cache);
}

Task LoadTaskYaml(const fs::path& path, const twin::RobotModel& robot) {
  return Load(path, &robot, nullptr);
}

std::vector<Task> LoadTasks(const fs::path& dir, std::optional<std::string> split) {
  std::optional<TaskSplit> wanted;
  if (split) wanted = ParseSplit(*split, "LoadTasks: split ");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw std::invalid_argument(dir.string() + ": not a folder of task files");
  }
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path());
  }
  if (files.empty()) throw std::invalid_argument(dir.string() + ": no task files (*.yaml)");
  std::sort(files.begin(), files.end(),
            [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
  std::map<std::string, twin::RobotModel> cache;
  std::vector<Task> tasks;
  for (const fs::path& f : files) {
    Task task = Load(f, nullptr, &cache);
    if (!wanted || task.split == *wanted) tasks.push_back(std::move(task));
  }
  return tasks;
}

void RequireSameRobot(const Task& first, const Task& task, const std::string& fix) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(first.robot_urdf, ec);
  const fs::path b = fs::weakly_canonical(task.robot_urdf, ec);
  if (a == b) return;
  throw std::invalid_argument(task.file.string() + ": robot '" + task.robot_urdf.string() + "' is not " +
                              first.file.string() + "'s '" + first.robot_urdf.string() +
                              "'; one robot model runs every task (" + fix + ")");
}

double SuccessPosition(const Task& task) {
  const double d = task.success.joint_displacement_min;
  return task.goal == TaskGoal::kOpen ? task.object_start + d : task.object_start - d;
}

bool IsSuccess(const Task& task, double object_position) {
  const double moved = task.goal == TaskGoal::kOpen ? object_position - task.object_start
                                                    : task.object_start - object_position;
  return moved >= task.success.joint_displacement_min - kSuccessRounding;
}

Eigen::VectorXd KitchenPositions(const Task& task, double object_position) {
  const twin::Joint& j = task.kitchen.joints()[task.kitchen.JointIndex(task.object_joint)];
  if (!(object_position >= j.lower && object_position <= j.upper)) {
    throw std::invalid_argument(task.file.string() + ": object joint '" + j.name + "' at " +
                                FormatNumber(object_position) + " " + Unit(j) +
                                " is outside its limits [" + FormatNumber(j.lower) + ", " +
                                FormatNumber(j.upper) + "] " + Unit(j));
  }
  Eigen::VectorXd q = task.kitchen.ZeroPositions();
  q[j.q_index] = object_position;
  return q;
}

Pose HandlePose_W(const Task& task, double object_position) {
  const std::vector<Pose> X_WL =
      task.kitchen.ForwardKinematics(KitchenPositions(task, object_position));
  return X_WL[task.kitchen.LinkIndex(task.handle_link)];
}

Eigen::Vector3d HandlePosition_B(const Task& task, double object_position) {
  return task.X_WB.inverse() * HandlePose_W(task, object_position).translation();
}

Eigen::VectorXd StartPositions(const Task& task, const twin::RobotModel& robot) {
  return robot.PositionsFromMap(task.start_posture, robot.ZeroPositions(),
                                task.file.string() + ": field 'start_posture'");
}

}  // namespace whirl::sim
