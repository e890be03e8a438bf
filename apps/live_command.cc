// The live sessions through the Stretch link (docs/live-training.md): `whirl calibrate capture
// --connect`, `whirl calibrate check --connect`, `whirl scene --connect` and `whirl record
// --connect`. Everything reaches the robot through link::LinkRobot; every move is screened.

#include "live_commands.h"

#include <signal.h>

#include <atomic>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "whirl/calibration/dataset.h"
#include "whirl/common/file_io.h"
#include "whirl/live/calibration_capture.h"
#include "whirl/live/live_scene.h"
#include "whirl/live/recorder.h"
#include "whirl/twin/dry_run.h"
#include "whirl/twin/screen.h"

namespace whirl::apps {
namespace {

namespace fs = std::filesystem;

void Line(const std::string& line) {
  std::printf("  %s\n", line.c_str());
  std::fflush(stdout);
}

// The tag the robot carries: --tag FILE, else the shipped card on the gripper's camera mount.
calibration::TagConfig LoadTag(const std::string& tag_yaml) {
  const fs::path file = tag_yaml.empty() ? fs::path(DefaultStretchUrdf()).parent_path() / "calibration-tag.yaml"
                                         : fs::path(tag_yaml);
  return calibration::LoadTagYaml(file);
}

// The twin that screens every move: the robot model and the scene (empty before a kitchen has one).
struct Twin {
  twin::RobotModel model;
  twin::Scene scene;
  twin::Screen screen;
  twin::SafetyFilter filter;
  twin::StretchIk ik;
  Twin(twin::RobotModel m, twin::Scene s)
      : model(std::move(m)), scene(std::move(s)), screen(model, scene), filter(screen), ik(model) {}
};

std::unique_ptr<Twin> MakeTwin(const std::string& scene_path) {
  twin::RobotModel model = twin::RobotModel::LoadUrdf(DefaultStretchUrdf());
  if (scene_path.empty()) {
    std::printf("no --scene: each move is screened for joint limits, speeds and self-collision only; keep the "
                "space around the arm clear\n");
    return std::make_unique<Twin>(std::move(model), twin::Scene::FromPoints({}, twin::SceneOptions{}));
  }
  const calibration::PointCloud cloud = calibration::LoadPointCloud(scene_path);
  return std::make_unique<Twin>(std::move(model), twin::SceneForDryRun(cloud, scene_path, twin::DryRunConfig{}, ""));
}

struct CaptureArgs {
  LinkArgs link;
  std::string out, tag, scene;
  live::CalibrationCaptureOptions options;
};

void RunCapture(CaptureArgs a) {
  const std::unique_ptr<Twin> t = MakeTwin(a.scene);
  a.options.tag = LoadTag(a.tag);
  if (fs::exists(a.out)) throw std::invalid_argument(a.out + ": exists already; choose another --out");
  const std::unique_ptr<link::LinkRobot> robot = ConnectLive(a.link, t->model);
  std::printf("capturing the calibration dataset: the robot moves the tag around where it stands now\n");
  std::fflush(stdout);
  const live::CalibrationCapture c = live::CaptureCalibration(*robot, t->model, t->ik, t->filter, a.options, Line);
  live::WriteCalibrationDataset(c, t->model, a.out);
  const Eigen::Vector3d p = c.solution.X_BC.translation();
  std::printf("wrote %zu frames (%d poses tried, %zu skipped) to %s; the solver's first look: camera at "
              "[%.3f, %.3f, %.3f] m in B, 1σ %.2f mm\nnext: whirl calibrate solve --dataset %s --out "
              "calibration.yaml\n",
              c.frames.size(), c.poses_tried, c.skipped.size(), a.out.c_str(), p.x(), p.y(), p.z(),
              c.solution.stddev_translation_m.norm() * 1e3, a.out.c_str());
}

std::atomic<bool> g_stop_recording{false};
extern "C" void OnStopRecording(int) { g_stop_recording.store(true); }

}  // namespace

void AddLinkArgs(CLI::App* cmd, LinkArgs& args, bool required) {
  CLI::Option* c = cmd->add_option("--connect", args.connect, "The robot's command endpoint (tcp://HOST:4710)");
  if (required) c->required();
  cmd->add_option("--keys", args.keys, "Keys folder (`whirl link keygen`): learner.key_secret, robot.key")
      ->check(CLI::ExistingDirectory);
}

std::unique_ptr<link::LinkRobot> ConnectLive(const LinkArgs& args, const twin::RobotModel& model,
                                             const std::string& log_prefix) {
  if (args.connect.rfind("tcp://", 0) != 0) {
    throw std::invalid_argument("--connect " + args.connect + ": not tcp://HOST:PORT");
  }
  link::ClientOptions o;
  o.connect = args.connect;
  o.keys = args.keys;
  o.log = [log_prefix](const std::string& line) { Line(log_prefix + line); };
  return std::make_unique<link::LinkRobot>(model, o);
}

void AddCalibrateCapture(CLI::App& cal, int* exit_code) {
  CLI::App* cmd = cal.add_subcommand(
      "capture", "Capture a calibration dataset live: the robot moves the tag through screened poses");
  auto a = std::make_shared<CaptureArgs>();
  AddLinkArgs(cmd, a->link, true);
  cmd->add_option("--out", a->out, "Dataset folder to write (must not exist)")->required();
  cmd->add_option("--tag", a->tag, "tag.yaml of the tag on the robot (default: assets/stretch/calibration-tag.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--scene", a->scene, "A scene of this kitchen (.pcd) to screen the moves against")
      ->check(CLI::ExistingFile);
  cmd->add_option("--seed", a->options.seed, "Seed of the poses")->check(kSeedValidator)->capture_default_str();
  cmd->add_option("--first-poses", a->options.first_round, "Poses before the solver is first asked")
      ->capture_default_str();
  cmd->add_option("--max-poses", a->options.max_poses, "Poses at most")->capture_default_str();
  cmd->callback([=] {
    RunCapture(*a);
    *exit_code = 0;
  });
}

int RunCalibrateCheckLive(const LinkArgs& link, const std::string& calibration_file, const std::string& tag_yaml,
                          int poses, double max_mm, double max_deg) {
  const std::unique_ptr<Twin> t = MakeTwin("");
  const calibration::StoredCalibration cal = calibration::LoadCalibrationYaml(calibration_file);
  live::LiveCheckOptions o;
  o.tag = LoadTag(tag_yaml);
  o.poses = poses;
  o.limits = {max_mm / 1e3, max_deg * M_PI / 180.0};
  const std::unique_ptr<link::LinkRobot> robot = ConnectLive(link, t->model);
  const calibration::CalibrationCheck check =
      live::CheckCalibrationLive(*robot, t->model, t->ik, t->filter, cal, calibration_file, o, Line);
  std::printf("Check of %s at %s: %s", calibration_file.c_str(), link.connect.c_str(),
              calibration::DescribeCheck(check, cal, o.limits, calibration_file).c_str());
  return check.verdict == calibration::CheckVerdict::kHolds ? 0 : 1;
}

void RunSceneLive(const LinkArgs& link, const std::string& calibration_file, const twin::SceneOptions& options,
                  const std::string& out, const std::string& colour_out) {
  const twin::RobotModel model = twin::RobotModel::LoadUrdf(DefaultStretchUrdf());
  const calibration::StoredCalibration cal = calibration::LoadCalibrationYaml(calibration_file);
  const std::unique_ptr<link::LinkRobot> robot = ConnectLive(link, model);
  live::LiveSceneOptions o;
  o.scene = options;
  const live::LiveScene s = live::CaptureScene(*robot, model, cal, calibration_file, o);
  calibration::SavePointCloud(twin::SceneFileCloud(s.scene), out);
  if (!colour_out.empty()) WriteBinaryFileAtomically(colour_out, s.frame.colour_png);
  const twin::SceneStats& st = s.scene.stats();
  std::printf("%d points: %d on the robot, %d floor, %d cropped -> %d obstacle voxels of %.0f mm; wrote %s%s\n",
              st.input_points, st.robot_points, st.floor_points, st.cropped_points, st.obstacle_voxels,
              s.scene.resolution_m() * 1e3, out.c_str(), colour_out.empty() ? "" : (" and " + colour_out).c_str());
}

void AddRecordCommand(CLI::App& app, int* exit_code) {
  CLI::App* cmd = app.add_subcommand(
      "record", "Record a person's demonstration with the robot's camera (colour + depth) until Ctrl-C");
  auto link = std::make_shared<LinkArgs>();
  auto out = std::make_shared<std::string>();
  auto options = std::make_shared<live::RecordOptions>();
  AddLinkArgs(cmd, *link, true);
  cmd->add_option("--out", *out, "Folder for the recording (must not exist)")->required();
  cmd->add_option("--fps", options->fps, "Frames per second asked for")->capture_default_str();
  cmd->add_option("--seconds", options->max_seconds, "Stop after this long (0: at Ctrl-C)")->capture_default_str();
  cmd->callback([=] {
    const twin::RobotModel model = twin::RobotModel::LoadUrdf(DefaultStretchUrdf());
    const std::unique_ptr<link::LinkRobot> robot = ConnectLive(*link, model);
    struct sigaction stop {};
    stop.sa_handler = OnStopRecording;
    sigaction(SIGINT, &stop, nullptr);
    sigaction(SIGTERM, &stop, nullptr);
    std::printf("recording to %s at up to %.0f frames per s; Ctrl-C stops\n", out->c_str(), options->fps);
    std::fflush(stdout);
    const live::RecordSummary s = live::RecordVideo(*robot, model, *out, *options, g_stop_recording, Line);
    std::printf("recorded %d frames in %.1f s (%.1f per s) to %s\nnext: run the hand detector on %s/frames "
                "(docs/live-training.md), then whirl prior\n",
                s.frames, s.seconds, s.rate_hz, out->c_str(), out->c_str());
    *exit_code = 0;
  });
}

}  // namespace whirl::apps
