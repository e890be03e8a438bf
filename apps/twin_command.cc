// `whirl robot`, `whirl lift`, `whirl scene`, `whirl dry-run`: the robot model, depth into the
// twin, and screening samples in a dry-run before any reaches the robot.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "live_commands.h"
#include "whirl/common/file_io.h"
#include "whirl/link/twin_wire.h"
#include "progress.h"
#include "twin_pictures.h"
#include "whirl/calibration/camera_model.h"
#include "whirl/calibration/camera_to_base.h"
#include "whirl/calibration/depth_lifting.h"
#include "whirl/calibration/point_cloud.h"
#include "whirl/common/json_lines.h"
#include "whirl/prior/prior.h"
#include "whirl/prior/prior_file.h"
#include "whirl/twin/config.h"
#include "whirl/twin/dry_run.h"
#include "whirl/twin/robot.h"
#include "whirl/twin/robot_model.h"
#include "whirl/twin/scene.h"
#include "whirl/twin/screen.h"
#include "whirl/twin/stretch_ik.h"
#include "whirl/twin/trajectory.h"

namespace whirl::apps {
namespace {

namespace fs = std::filesystem;
using calibration::PointCloud;
using twin::Joint;
using twin::JointType;
using twin::Psi;
using twin::RobotModel;

const char* TypeName(JointType t) {
  switch (t) {
    case JointType::kFixed: return "fixed";
    case JointType::kPrismatic: return "prismatic";
    case JointType::kRevolute: return "revolute";
    case JointType::kContinuous: return "continuous";
    case JointType::kPlanar: return "planar";
  }
  return "?";
}


RobotModel LoadRobot(const std::string& urdf, const std::vector<std::string>& package_paths) {
  std::vector<fs::path> paths(package_paths.begin(), package_paths.end());
  return RobotModel::LoadUrdf(urdf.empty() ? DefaultStretchUrdf() : urdf, paths);
}

// The Stretch's stowed posture, next to its model (assets/stretch/stow.yaml).
std::string DefaultStretchStow() { return (fs::path(DefaultStretchUrdf()).parent_path() / "stow.yaml").string(); }

Eigen::VectorXd StartPosture(const RobotModel& robot, const std::string& joints_yaml) {
  const Eigen::VectorXd zero = robot.ZeroPositions();
  if (joints_yaml.empty()) return zero;
  return robot.PositionsFromMap(twin::LoadJointsYaml(joints_yaml), zero, joints_yaml);
}

// dry-run's start: --start, else the Stretch's stow for the Stretch's model, else every joint at 0;
// `file` is empty for the last, `origin` says which it is.
struct DryRunStart {
  std::string file, origin;
};
DryRunStart ChooseDryRunStart(const std::string& start, const std::string& urdf) {
  if (!start.empty()) return {start, "--start " + start};
  if (urdf.empty()) return {DefaultStretchStow(), "without --start: the Stretch's stow, " + DefaultStretchStow()};
  return {"", "without --start every joint is at 0 within its limits"};
}

void PrintTree(const RobotModel& robot, int link, int depth) {
  const auto& links = robot.links();
  std::printf("%*s%s%s\n", 2 * depth, "", links[link].name.c_str(),
              links[link].collisions.empty() ? "" : "  [collision]");
  for (const Joint& j : robot.joints()) {
    if (j.parent_link != link) continue;
    std::printf("%*s└ %s (%s", 2 * depth + 2, "", j.name.c_str(), TypeName(j.type));
    if (j.type != JointType::kFixed) {
      const bool linear = j.type == JointType::kPrismatic || j.type == JointType::kPlanar;
      std::printf(", axis [%g %g %g]", j.axis.x(), j.axis.y(), j.axis.z());
      if (std::isfinite(j.lower)) {
        std::printf(", %.3f .. %.3f %s", j.lower, j.upper, linear ? "m" : "rad");
      } else {
        std::printf(", unbounded");
      }
      if (std::isfinite(j.max_velocity)) std::printf(", %.2f %s", j.max_velocity, linear ? "m/s" : "rad/s");
    }
    std::printf(")\n");
    PrintTree(robot, j.child_link, depth + 2);
  }
}

std::vector<double> ParseList(const std::string& text, const char* what) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw std::invalid_argument(std::string(what) + ": '" + item + "' is not a number");
    }
  }
  return out;
}

struct DryRunArgs {
  std::string scene_path, urdf, start, samples, prior;
  int count = 30;
  std::string sigma = "1";
  std::uint64_t seed = 0;
  std::string out, picture, image, calib, config, wire;
  double clearance = twin::ScreenOptions{}.clearance_m;
  double contact = twin::ScreenOptions{}.contact_radius_m;
};

// --wire: each passing sample's trajectory as the link would send it (the execute's `trajectory`,
// docs/robot-link.md), one JSON line per sample: {"index", "trajectory"}.
void WriteWireTrajectories(const RobotModel& robot, const std::vector<twin::Trajectory>& trajectories,
                           const std::vector<twin::Verdict>& verdicts, const std::string& path) {
  std::string lines;
  int n = 0;
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    if (!verdicts[i].ok) continue;
    lines += nlohmann::json{{"index", i}, {"trajectory", link::ToJson(link::ToWire(robot, trajectories[i]))}}.dump() + "\n";
    ++n;
  }
  WriteTextFileAtomically(path, lines);
  std::printf("wrote %s: the %d passing samples' trajectories as the link sends them\n", path.c_str(), n);
}

// `clearance_given`, `contact_given`: the flags were on the command line (they override the
// config's values; without a config they are the defaults).
void RunDryRun(const DryRunArgs& a, bool clearance_given, bool contact_given) {
  if (a.samples.empty() && a.prior.empty()) throw std::invalid_argument("dry-run: give --samples or --prior");
  const RobotModel robot = LoadRobot(a.urdf, {});
  const DryRunStart start = ChooseDryRunStart(a.start, a.urdf);
  const Eigen::VectorXd q0 = StartPosture(robot, start.file);
  const PointCloud cloud = calibration::LoadPointCloud(a.scene_path);
  twin::DryRunConfig cfg = a.config.empty() ? twin::DryRunConfig{} : twin::LoadDryRunConfigYaml(a.config);
  if (a.config.empty() || clearance_given) cfg.screen.clearance_m = a.clearance;
  if (a.config.empty() || contact_given) cfg.screen.contact_radius_m = a.contact;
  const twin::Scene scene = twin::SceneForDryRun(cloud, a.scene_path, cfg, a.config);
  const twin::StretchIk ik(robot);
  const twin::Screen screen(robot, scene, cfg.screen);
  const std::vector<Psi> psis =
      !a.samples.empty() ? twin::ReadSamplesJsonl(a.samples)
                         : twin::ResidualsAround(prior::LoadPriorPsi(a.prior),
                                                 ParseList(a.sigma, "--sigma"), a.count, a.seed);
  // A start that fails the screen would reject every sample at step 0: say so once.
  if (const twin::Verdict verdict = twin::SafetyFilter(screen).CheckStart(q0); !verdict.ok) {
    throw std::invalid_argument(twin::StartPostureMessage(verdict) + " (" + start.origin +
                                (a.start.empty() ? "; give --start joints.yaml)" : ")"));
  }
  std::printf("start posture: %s\n", start.file.empty() ? "every joint at 0 within its limits" : start.file.c_str());
  std::vector<twin::Trajectory> trajectories;
  std::vector<twin::Verdict> verdicts;
  Progress progress("screening", static_cast<int>(psis.size()));
  std::string lines;
  std::map<std::string, int> by_reason;
  std::printf("%5s  %-16s %5s  %-28s %s\n", "index", "verdict", "step", "link", "detail");
  for (size_t i = 0; i < psis.size(); ++i) {
    trajectories.push_back(twin::MakeTrajectory(robot, ik, q0, psis[i], cfg.trajectory));
    verdicts.push_back(screen.Check(trajectories.back()));
    const twin::Verdict& v = verdicts.back();
    ++by_reason[v.reason];
    lines += twin::VerdictJsonLine(i, v) + "\n";
    std::printf("%5zu  %-16s %5d  %-28s %s\n", i, v.reason.c_str(), v.step, v.link.c_str(), v.detail.c_str());
    progress.Update(static_cast<int>(i + 1));
  }
  {
    const fs::path p(a.out);
    if (p.has_parent_path()) fs::create_directories(p.parent_path());
    std::ofstream f(p);
    if (!f) throw std::runtime_error(a.out + ": cannot write");
    f << lines;
  }
  if (!a.wire.empty()) WriteWireTrajectories(robot, trajectories, verdicts, a.wire);
  std::printf("summary: %zu samples:", psis.size());
  for (const auto& [reason, n] : by_reason) std::printf("  %s %d", reason.c_str(), n);
  std::printf("\nwrote %s\n", a.out.c_str());
  if (!a.picture.empty()) {
    std::optional<DryRunCamera> camera;
    if (!a.image.empty() || !a.calib.empty()) {
      if (a.image.empty() || a.calib.empty()) throw std::invalid_argument("--image and --calibration go together");
      const auto stored = calibration::LoadCalibrationYaml(a.calib);
      camera = DryRunCamera{cv::imread(a.image, cv::IMREAD_COLOR), stored.camera, stored.X_BC};
      if (camera->image.empty()) throw std::invalid_argument(a.image + ": cannot read an image");
    }
    for (const auto& path : DrawDryRunPictures(robot, q0, scene, trajectories, verdicts, camera, a.picture)) {
      std::printf("wrote %s\n", path.c_str());
    }
  }
  }

void AddRobotCommand(CLI::App& app, int* exit_code) {
  CLI::App* cmd = app.add_subcommand("robot", "Print a robot model's kinematic tree and link poses");
  auto urdf = std::make_shared<std::string>();
  auto packages = std::make_shared<std::vector<std::string>>();
  auto joints = std::make_shared<std::string>();
  auto link = std::make_shared<std::string>();
  auto picture = std::make_shared<std::string>();
  cmd->add_option("--urdf", *urdf, "URDF file (default: assets/stretch/stretch.urdf)")->check(CLI::ExistingFile);
  cmd->add_option("--package-path", *packages, "Folders searched for package:// URIs");
  cmd->add_option("--joints", *joints, "joints.yaml: joint name -> position")->check(CLI::ExistingFile);
  cmd->add_option("--link", *link, "Print this link's pose in the root frame (B) as JSON");
  cmd->add_option("--picture", *picture, "Write a PNG of the robot (front and top views)");
  cmd->callback([=] {
    const RobotModel robot = LoadRobot(*urdf, *packages);
    const Eigen::VectorXd q = StartPosture(robot, *joints);
    if (link->empty()) {
      std::printf("%s: %zu links, %zu joints, %d positions\n", robot.name().c_str(),
                  robot.links().size(), robot.joints().size(), robot.num_positions());
      PrintTree(robot, robot.topological_order().front(), 0);
    } else {
      const auto X = robot.ForwardKinematics(q)[robot.LinkIndex(*link)];
      const Eigen::Quaterniond quat(X.rotation());
      nlohmann::ordered_json j;
      j["link"] = *link;
      j["translation"] = {X.translation().x(), X.translation().y(), X.translation().z()};
      j["quaternion_xyzw"] = {quat.x(), quat.y(), quat.z(), quat.w()};
      std::cout << j.dump() << "\n";
    }
    if (!picture->empty()) {
      DrawRobotPicture(robot, q, *picture);
      std::fprintf(stderr, "wrote %s\n", picture->c_str());
    }
    *exit_code = 0;
  });
}

void AddLiftCommand(CLI::App& app, int* exit_code) {
  CLI::App* cmd = app.add_subcommand("lift", "Lift a depth image into a point cloud (B with a calibration, else C)");
  auto depth = std::make_shared<std::string>();
  auto camera = std::make_shared<std::string>();
  auto calib = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto options = std::make_shared<calibration::LiftOptions>();
  cmd->add_option("--depth", *depth, "Depth PNG (uint16) or a float image in metres")->required()->check(CLI::ExistingFile);
  cmd->add_option("--camera", *camera, "camera.yaml of the depth-aligned camera")->required()->check(CLI::ExistingFile);
  cmd->add_option("--calibration", *calib, "calibration.yaml: points in B through X_BC")->check(CLI::ExistingFile);
  cmd->add_option("--depth-scale", options->depth_scale_m_per_unit, "Metres per depth unit")->capture_default_str();
  cmd->add_option("--voxel", options->voxel_m, "Voxel edge for downsampling (m, 0 = off)")->capture_default_str();
  cmd->add_option("--outlier-neighbours", options->outlier_neighbours, "Statistical outlier removal k (0 = off)")->capture_default_str();
  cmd->add_flag("--organized", options->organized, "Keep the image grid (NaN where invalid)");
  cmd->add_option("--out", *out, "cloud.pcd or cloud.ply")->required();
  cmd->callback([=] {
    const calibration::CameraModel cam = calibration::LoadCameraYaml(*camera);
    const cv::Mat image = cv::imread(*depth, cv::IMREAD_ANYDEPTH);
    if (image.empty()) throw std::invalid_argument(*depth + ": cannot read a depth image");
    calibration::LiftOptions o = *options;
    Pose X = Pose::Identity();
    o.frame = "C";
    if (!calib->empty()) {
      X = calibration::LoadCalibrationYaml(*calib).X_BC;
      o.frame = "B";
    }
    const PointCloud cloud = calibration::LiftDepth(image, cam, X, o);
    calibration::SavePointCloud(cloud, *out);
    std::printf("lifted %zu points (frame %s) to %s\n", cloud.size(), o.frame.c_str(), out->c_str());
    *exit_code = 0;
  });
}

void AddSceneCommand(CLI::App& app, int* exit_code) {
  CLI::App* cmd = app.add_subcommand("scene", "Turn a cloud in B into the twin's scene: robot and floor removed, obstacles in 2 cm voxels");
  auto cloud = std::make_shared<std::string>();
  auto urdf = std::make_shared<std::string>();
  auto joints = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto options = std::make_shared<twin::SceneOptions>();
  auto link = std::make_shared<LinkArgs>();
  auto calib = std::make_shared<std::string>();
  auto colour = std::make_shared<std::string>();
  CLI::Option* c = cmd->add_option("--cloud", *cloud, "Point cloud in B (.pcd or .ply)")->check(CLI::ExistingFile);
  AddLinkArgs(cmd, *link, false);
  cmd->get_option("--connect")->description("Or: capture depth live at the robot's posture (tcp://HOST:PORT)")->excludes(c);
  cmd->add_option("--calibration", *calib, "With --connect: calibration.yaml, to lift the depth into B")
      ->check(CLI::ExistingFile);
  cmd->add_option("--colour", *colour, "With --connect: also write the colour frame (PNG) here");
  cmd->add_option("--urdf", *urdf, "Robot model for the self-filter (default: the Stretch)")->check(CLI::ExistingFile);
  cmd->add_option("--joints", *joints, "The robot's joint state when the cloud was taken")->check(CLI::ExistingFile);
  cmd->add_option("--resolution", options->resolution_m, "Obstacle voxel edge (m)")->capture_default_str();
  cmd->add_option("--padding", options->self_filter_padding_m, "Self-filter padding (m)")->capture_default_str();
  cmd->add_option("--out", *out, "scene.pcd or scene.ply")->required();
  cmd->callback([=] {
    if (!link->connect.empty()) {
      if (calib->empty()) throw std::invalid_argument("scene --connect needs --calibration calibration.yaml");
      if (!urdf->empty() || !joints->empty()) {
        throw std::invalid_argument("scene --connect takes the joints from the robot: no --urdf or --joints");
      }
      RunSceneLive(*link, *calib, *options, *out, *colour);
      *exit_code = 0;
      return;
    }
    if (cloud->empty()) throw std::invalid_argument("scene needs --cloud FILE or --connect tcp://HOST:PORT");
    const PointCloud in = calibration::LoadPointCloud(*cloud);
    const RobotModel robot = LoadRobot(*urdf, {});
    const Eigen::VectorXd q = StartPosture(robot, *joints);
    const twin::Scene scene = twin::Scene::FromPoints(in.points, *options, &robot, &q);
    calibration::SavePointCloud(twin::SceneFileCloud(scene), *out);
    const auto& s = scene.stats();
    std::printf("%d points: %d on the robot, %d floor, %d cropped -> %d obstacle voxels of %.0f mm; wrote %s\n",
                s.input_points, s.robot_points, s.floor_points, s.cropped_points, s.obstacle_voxels,
                options->resolution_m * 1e3, out->c_str());
    *exit_code = 0;
  });
}

void AddDryRunCommand(CLI::App& app, int* exit_code) {
  CLI::App* cmd = app.add_subcommand("dry-run", "Screen samples in the twin: every trajectory checked before any reaches the robot");
  auto o = std::make_shared<DryRunArgs>();
  cmd->add_option("--scene", o->scene_path, "Scene cloud in B (.pcd or .ply)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--urdf", o->urdf, "Robot model (default: the Stretch)")->check(CLI::ExistingFile);
  cmd->add_option("--start", o->start, "joints.yaml of the start posture (default: the Stretch's stow, assets/stretch/stow.yaml; with --urdf every joint at 0)")->check(CLI::ExistingFile);
  auto* s_opt = cmd->add_option("--samples", o->samples, "samples.jsonl: {\"psi\": [13]} per line")->check(CLI::ExistingFile);
  auto* p_opt = cmd->add_option("--prior", o->prior, "prior.yaml (psi: 13 numbers): draw residuals around it")->check(CLI::ExistingFile);
  s_opt->excludes(p_opt);
  cmd->add_option("--count", o->count, "With --prior: how many samples")->capture_default_str();
  cmd->add_option("--sigma", o->sigma, "With --prior: 1σ of the residual in the learner's units (0.05 m, 0.3 rad, 0.5); one number or 13")->capture_default_str();
  cmd->add_option("--seed", o->seed, "With --prior: seed of the draws")
      ->check(kSeedValidator)->capture_default_str();
  cmd->add_option("--config", o->config, "Scene, trajectory and screen options (YAML; assets/config/screen.yaml lists them)")->check(CLI::ExistingFile);
  cmd->add_option("--clearance", o->clearance, "Scene clearance (m); overrides the config")->capture_default_str();
  cmd->add_option("--contact-radius", o->contact, "Contact zone radius (m); overrides the config")->capture_default_str();
  cmd->add_option("--out", o->out, "verdicts.jsonl")->required();
  cmd->add_option("--wire", o->wire, "Also write the passing samples' trajectories as the link sends them (JSON lines)");
  cmd->add_option("--picture", o->picture, "Folder for PNGs: top-down view, and the camera view with --image and --calibration");
  cmd->add_option("--image", o->image, "Camera image to draw the trajectories on")->check(CLI::ExistingFile);
  cmd->add_option("--calibration", o->calib, "calibration.yaml (X_BC, intrinsics) for the camera view")->check(CLI::ExistingFile);
  cmd->callback([=] {
    RunDryRun(*o, cmd->count("--clearance") > 0, cmd->count("--contact-radius") > 0);
    *exit_code = 0;
  });
}

}  // namespace

std::string DefaultStretchUrdf() {
  // The project's Stretch, found next to the executable's source tree or installed assets.
  for (const fs::path& p : {fs::path(WHIRL_ASSETS_DIR) / "stretch/stretch.urdf",
                            fs::path("assets/stretch/stretch.urdf")}) {
    if (fs::exists(p)) return p.string();
  }
  throw std::invalid_argument("assets/stretch/stretch.urdf not found");
}

void AddTwinCommands(CLI::App& app, int* exit_code) {
  AddRobotCommand(app, exit_code);
  AddLiftCommand(app, exit_code);
  AddSceneCommand(app, exit_code);
  AddDryRunCommand(app, exit_code);
}

}  // namespace whirl::apps
