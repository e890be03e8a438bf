#include "whirl/sim/calibration_views.h"

#include <cmath>
#include <fstream>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "whirl/calibration/dataset.h"
#include "whirl/common/pose.h"
#include "whirl/sim/kitchen_view.h"
#include "whirl/sim/rgbd_camera.h"
#include "whirl/twin/scene.h"
#include "whirl/twin/screen.h"

namespace whirl::sim {
namespace {


// Points on the faces of box shapes, `spacing` apart (other shapes: their bounding boxes), in W.
std::vector<Eigen::Vector3f> SurfacePoints(const std::vector<twin::RenderShape>& shapes, double spacing) {
  std::vector<Eigen::Vector3f> out;
  for (const twin::RenderShape& rs : shapes) {
    Eigen::Vector3d h = rs.shape.size / 2;
    if (rs.shape.kind == twin::CollisionShape::Kind::kCylinder) h = Eigen::Vector3d(rs.shape.size.x(), rs.shape.size.x(), rs.shape.size.y() / 2);
    if (rs.shape.kind == twin::CollisionShape::Kind::kSphere) h = Eigen::Vector3d::Constant(rs.shape.size.x());
    const Pose X = rs.X_WL * rs.shape.X_LS;
    for (int axis = 0; axis < 3; ++axis) {
      const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
      for (double side : {-1.0, 1.0}) {
        for (double u = -h[a1]; u <= h[a1] + 1e-9; u += spacing) {
          for (double v = -h[a2]; v <= h[a2] + 1e-9; v += spacing) {
            Eigen::Vector3d p;
            p[axis] = side * h[axis];
            p[a1] = u;
            p[a2] = v;
            out.push_back((X * p).cast<float>());
          }
        }
      }
    }
  }
  return out;
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path.string() + ": cannot write");
  f << text;
}

std::string PoseYaml(const char* name, const Pose& X) {
  const Eigen::Vector3d t = X.translation();
  const Eigen::Vector4d q = QuaternionXyzw(X);
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "%s:\n  translation: [%.17g, %.17g, %.17g]\n  quaternion_xyzw: [%.17g, %.17g, %.17g, %.17g]\n",
                name, t.x(), t.y(), t.z(), q[0], q[1], q[2], q[3]);
  return buf;
}

}  // namespace

bool SimCalibrationOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& r) {
    if (why != nullptr) *why = r;
    return false;
  };
  if (poses < 3 || poses > 500) return fail("poses must be in 3..500");
  if (!(tag_size_m > 0.01 && tag_size_m < 0.2)) return fail("tag_size_m must be in 0.01..0.2");
  if (tag_id < 0 || tag_id >= calibration::TagFamilyCodeCount(family)) return fail("tag id not in the family");
  return true;
}

SimCalibrationTruth WriteSimCalibrationDataset(const Task& task, const twin::RobotModel& robot,
                                               const SimCalibrationOptions& options,
                                               const std::filesystem::path& folder) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("sim calibration: " + why);
  const int mount = robot.LinkIndex(options.mount_link);
  SimCalibrationTruth truth;
  truth.X_BC = task.X_BC;
  // On the gripper body's top face (box centred at (0, -0.037, 0), 9.8 cm tall), facing +z of the
  // link: x_T = x_M, y_T = -y_M, z_T = -z_M (into the tag).
  truth.X_MT = Pose::Identity();
  truth.X_MT.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  truth.X_MT.translation() = Eigen::Vector3d(0.0, -0.037, 0.0495);

  const Pose X_WC = task.X_WB * task.X_BC;
  const SimulatedRgbdCamera camera(task.camera, X_WC);
  std::vector<twin::RenderShape> kitchen =
      KitchenRenderShapes(task, KitchenPositions(task, task.object_start));
  // The kitchen in B, for rejecting poses that would put the arm into it.
  std::vector<Eigen::Vector3f> kitchen_B;
  for (const auto& p : SurfacePoints(kitchen, 0.02)) kitchen_B.push_back((task.X_WB.inverse() * p.cast<double>()).cast<float>());
  const twin::Scene kitchen_scene = twin::Scene::FromPoints(kitchen_B, {});
  const twin::Screen collision_check(robot, kitchen_scene);
  kitchen.push_back(FloorRenderShape());  // the depth frames see it, and the solver uses it
  const Eigen::VectorXd q_start = StartPositions(task, robot);
  const auto corners_T = calibration::TagCornersInT(options.tag_size_m);

  std::filesystem::create_directories(folder / "frames");
  if (options.depth) std::filesystem::create_directories(folder / "depth");
  std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ULL + 101);
  std::uniform_real_distribution<double> U(-1, 1);
  auto set = [&](Eigen::VectorXd& q, const char* joint, double v) {
    q[robot.joints()[robot.JointIndex(joint)].q_index] = v;
  };
  std::string samples;
  while (truth.frames < options.poses) {
    if (++truth.attempts > 20000) {
      throw std::runtime_error("sim calibration: found only " + std::to_string(truth.frames) +
                               " poses with the tag in view of the camera of " + task.file.string());
    }
    Eigen::VectorXd q = q_start;
    // Spread as the capture guide asks: lift, arm, base translation and rotation, dex wrist.
    set(q, "translate_mobile_base", 0.2 * U(rng));
    set(q, "rotate_mobile_base", 0.5 * U(rng));
    set(q, "joint_lift", 0.7 + 0.35 * U(rng));
    set(q, "joint_arm", 0.25 + 0.25 * U(rng));
    set(q, "joint_wrist_yaw", 0.35 + 0.85 * U(rng));
    set(q, "joint_wrist_pitch", -0.25 + 0.4 * U(rng));
    set(q, "joint_wrist_roll", 0.5 * U(rng));
    if (!collision_check.CheckConfiguration(q, nullptr, Eigen::Vector3d::Zero()).ok) continue;
    const Pose X_BM = robot.ForwardKinematics(q)[mount];
    const Pose X_WT = task.X_WB * X_BM * truth.X_MT;
    const Pose X_CT = X_WC.inverse() * X_WT;
    // Facing the camera within 60 degrees, corners 15 px inside, edges >= 20 px.
    if ((-X_CT.linear().col(2)).dot(-X_CT.translation().normalized()) < std::cos(60.0 * M_PI / 180)) continue;
    std::array<Eigen::Vector2d, 4> px;
    bool ok = true;
    for (int k = 0; k < 4 && ok; ++k) {
      const auto uv = task.camera.Project(X_CT * corners_T[k]);
      ok = uv && task.camera.InImage(*uv, 15.0);
      if (ok) px[k] = *uv;
    }
    if (!ok) continue;
    double edge = 1e9;
    for (int k = 0; k < 4; ++k) edge = std::min(edge, (px[k] - px[(k + 1) % 4]).norm());
    if (edge < 20.0) continue;
    std::vector<twin::RenderShape> shapes = kitchen;
    const auto robot_shapes = twin::ShapesOf(robot, q, task.X_WB, kLabelRobot, {70, 70, 70});
    shapes.insert(shapes.end(), robot_shapes.begin(), robot_shapes.end());
    RenderTag tag;
    tag.family = options.family;
    tag.id = options.tag_id;
    tag.size_m = options.tag_size_m;
    tag.X_WT = X_WT;
    tag.label = kLabelTag;
    RgbdOptions render;
    render.seed = options.seed * 1000 + truth.attempts;
    const RgbdFrame frame = camera.Render(shapes, {tag}, render);
    // Unoccluded: the tag's label at the four corners (just inside) and the centre.
    bool seen = true;
    const Eigen::Vector2d centre = 0.25 * (px[0] + px[1] + px[2] + px[3]);
    for (int k = 0; k < 4 && seen; ++k) {
      const Eigen::Vector2d p = px[k] + 0.15 * (centre - px[k]);
      seen = frame.label.at<std::uint16_t>(static_cast<int>(std::lround(p.y())), static_cast<int>(std::lround(p.x()))) == kLabelTag;
    }
    if (!seen) continue;
    char name[32];
    std::snprintf(name, sizeof(name), "%03d.png", truth.frames);
    if (!cv::imwrite((folder / "frames" / name).string(), frame.colour_bgr)) {
      throw std::runtime_error((folder / "frames" / name).string() + ": cannot write");
    }
    nlohmann::ordered_json j;
    j["image"] = std::string("frames/") + name;
    if (options.depth) {
      cv::imwrite((folder / "depth" / name).string(), frame.depth_mm);
      j["depth"] = std::string("depth/") + name;
    }
    const Eigen::Vector3d t = X_BM.translation();
    const Eigen::Vector4d quat = QuaternionXyzw(X_BM);
    j["X_BM"] = {{"translation", {t.x(), t.y(), t.z()}}, {"quaternion_xyzw", {quat[0], quat[1], quat[2], quat[3]}}};
    samples += j.dump() + "\n";
    ++truth.frames;
  }
  WriteText(folder / "samples.jsonl", samples);
  calibration::SaveCameraYaml(task.camera, folder / "camera.yaml");
  calibration::TagConfig tag;
  tag.family = options.family;
  tag.id = options.tag_id;
  tag.size_m = options.tag_size_m;
  tag.mount_link = options.mount_link;
  calibration::SaveTagYaml(tag, folder / "tag.yaml");
  WriteText(folder / "ground_truth.yaml",
            "# Ground truth of `whirl sim calibration` for " + task.file.filename().string() + "\n" +
                PoseYaml("X_BC", truth.X_BC) + PoseYaml("X_MT", truth.X_MT));
  return truth;
}

}  // namespace whirl::sim
