// `whirl prior`: the human prior Ψ of one demonstration video, from its 100DOH detections and
// aligned depth frames (docs/prior.md).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "plot.h"
#include "whirl/calibration/camera_model.h"
#include "whirl/calibration/camera_to_base.h"
#include "whirl/prior/prior.h"
#include "whirl/prior/prior_file.h"
#include "whirl/prior/reach.h"

namespace whirl::apps {
namespace {

namespace fs = std::filesystem;
using calibration::CameraModel;
using prior::HumanPrior;
using prior::PriorTrackSample;

constexpr double kDeg = 180.0 / M_PI;

// A depth frame as a picture: near red, far blue (turbo) between the 2nd and 98th percentile of
// the valid depths, no depth black.
cv::Mat ColouriseDepth(const cv::Mat& depth) {
  const cv::Mat valid = depth > 0;
  std::vector<std::uint16_t> values;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      if (const auto d = depth.at<std::uint16_t>(v, u)) values.push_back(d);
    }
  }
  double lo = 0, hi = 1;
  if (!values.empty()) {
    auto at = [&](double q) {
      auto it = values.begin() + static_cast<std::ptrdiff_t>(q * (values.size() - 1));
      std::nth_element(values.begin(), it, values.end());
      return static_cast<double>(*it);
    };
    lo = at(0.02);
    hi = at(0.98);
  }
  if (!(hi > lo)) hi = lo + 1;
  cv::Mat scaled;
  depth.convertTo(scaled, CV_8U, -255.0 / (hi - lo), 255.0 * hi / (hi - lo));
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), ~valid);
  return colour;
}

// The video frame at t_interaction: the colour frame from `frames_dir` when given, else the
// colourised depth frame.
cv::Mat Backdrop(const HumanPrior& prior, const std::string& frames_dir, const fs::path& depth_dir,
                 std::string* what) {
  if (!frames_dir.empty()) {
    const fs::path path = prior::FramePath(frames_dir, prior.frame_interaction);
    if (!fs::exists(path)) throw std::invalid_argument(path.string() + ": colour frame not found");
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (image.empty())
      throw std::invalid_argument(path.string() + ": cannot read the colour frame");
    *what = "colour frame " + std::to_string(prior.frame_interaction);
    return image;
  }
  const fs::path path = prior::FramePath(depth_dir, prior.frame_interaction);
  const cv::Mat depth = cv::imread(path.string(), cv::IMREAD_ANYDEPTH);
  if (depth.empty() || depth.type() != CV_16UC1) {
    throw std::invalid_argument(path.string() + ": cannot read the depth frame");
  }
  *what = "depth frame " + std::to_string(prior.frame_interaction) + " (near red, far blue)";
  return ColouriseDepth(depth);
}

void DrawPicture(const HumanPrior& prior, const CameraModel& camera, const Pose& X_BC,
                 cv::Mat image, const std::string& backdrop, const std::string& path) {
  const cv::Scalar white(255, 255, 255), grey(170, 170, 170), green(60, 200, 60),
      yellow(0, 215, 255), red(40, 40, 230), blue(220, 120, 30), magenta(200, 60, 200);
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const Pose X_CB = X_BC.inverse();
  auto project = [&](const Eigen::Vector3d& p_B) -> std::optional<cv::Point2d> {
    const auto uv = camera.Project(X_CB * p_B);
    if (!uv) return std::nullopt;
    return cv::Point2d(uv->x(), uv->y());
  };

  // The waypoints, joined by the straight 3-D segments the robot follows (sampled, so that the
  // lens distortion bends them as the camera would see them).
  const Eigen::Vector3d w[3] = {prior.h_interaction_B, prior.h_mid_B, prior.h_end_B};
  for (int k = 0; k < 2; ++k) {
    std::optional<cv::Point2d> prev;
    for (int i = 0; i <= 20; ++i) {
      const auto p = project(w[k] + (w[k + 1] - w[k]) * (i / 20.0));
      if (p && prev) cv::line(image, *prev, *p, magenta, 1, cv::LINE_AA);
      prev = p;
    }
  }
  // The hand track: box centres, green inside the contact segment, grey outside.
  std::optional<cv::Point2d> last;
  for (const PriorTrackSample& s : prior.track) {
    if (!s.detected) continue;
    const cv::Point2d p(s.centre_px.x(), s.centre_px.y());
    const bool in = s.frame >= prior.frame_interaction && s.frame <= prior.frame_end;
    if (last) cv::line(image, *last, p, in ? green : grey, 1, cv::LINE_AA);
    cv::circle(image, p, 2, in ? green : grey, cv::FILLED, cv::LINE_AA);
    last = p;
  }
  // The approach: from the pre-contact pose 10 cm back along the gripper's pointing direction.
  const double cy = std::cos(prior.yaw_rad), sy = std::sin(prior.yaw_rad);
  const double cp = std::cos(prior.pitch_rad), sp = std::sin(prior.pitch_rad);
  const Eigen::Vector3d pointing(sy * cp, -cy * cp, sp);
  const auto pre = project(prior.h_interaction_B - 0.10 * pointing);
  const auto at = project(prior.h_interaction_B);
  if (pre && at) cv::arrowedLine(image, *pre, *at, yellow, 2, cv::LINE_AA, 0, 0.25);
  const char* names[3] = {"interaction", "mid", "end"};
  const cv::Scalar colours[3] = {red, magenta, blue};
  for (int k = 0; k < 3; ++k) {
    if (const auto p = project(w[k])) {
      cv::circle(image, *p, 6, colours[k], 2, cv::LINE_AA);
      // A white halo keeps the label legible over the track and any backdrop.
      cv::putText(image, names[k], *p + cv::Point2d(8, -8), font, 0.45, white, 3, cv::LINE_AA);
      cv::putText(image, names[k], *p + cv::Point2d(8, -8), font, 0.45, colours[k], 1, cv::LINE_AA);
    }
  }
  char line1[160], line2[160];
  std::snprintf(line1, sizeof(line1), "%s hand in contact frames %d-%d (%.2f-%.2f s), gripper %s",
                prior::HandSideName(prior.hand), prior.frame_interaction, prior.frame_end,
                prior.t_interaction_s, prior.t_end_s, prior.grasp ? "closed" : "open");
  std::snprintf(line2, sizeof(line2), "yaw %.1f deg, pitch %.1f deg, roll %.1f deg;  on %s",
                prior.yaw_rad * kDeg, prior.pitch_rad * kDeg, prior.roll_rad * kDeg,
                backdrop.c_str());
  cv::rectangle(image, {0, 0}, {image.cols, 56}, white, cv::FILLED);
  cv::putText(image, line1, {6, 16}, font, 0.45, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  cv::putText(image, line2, {6, 33}, font, 0.4, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  cv::putText(image,
              "dots: hand box centres (green in contact); circles: waypoints; arrow: approach",
              {6, 50}, font, 0.38, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);

  // The contact strip chart below the frame.
  Chart chart;
  chart.title = "Contact of the " + std::string(prior::HandSideName(prior.hand)) + " hand";
  chart.x_label = "frame";
  chart.y_label = "contact";
  chart.x_min = prior.track.front().frame;
  chart.x_max = prior.track.back().frame;
  chart.y_min = -0.2;
  chart.y_max = 1.3;
  Series segment{{}, {}, cv::Scalar(200, 235, 200), "contact segment", Series::Kind::kBars};
  Series raw{{}, {}, cv::Scalar(120, 120, 120), "c_t (100DOH state 3/4)"};
  Series missed{{}, {}, red, "hand not detected"};
  Series smooth{{}, {}, blue, "Savitzky-Golay", Series::Kind::kLine};
  for (const PriorTrackSample& s : prior.track) {
    if (s.frame >= prior.frame_interaction && s.frame <= prior.frame_end) {
      segment.x.push_back(s.frame);
      segment.y.push_back(1.2);
    }
    (s.detected ? raw : missed).x.push_back(s.frame);
    (s.detected ? raw : missed).y.push_back(s.detected ? s.contact : -0.1);
    smooth.x.push_back(s.frame);
    smooth.y.push_back(s.contact_smoothed);
  }
  chart.series = {segment, raw, missed, smooth};
  chart.rules.push_back({0.5, cv::Scalar(40, 40, 220), "threshold"});
  cv::Mat canvas(image.rows + 240, std::max(image.cols, 640), CV_8UC3, white);
  image.copyTo(canvas(cv::Rect(0, 0, image.cols, image.rows)));
  chart.Draw(canvas, cv::Rect(0, image.rows, canvas.cols, 240));
  WritePng(path, canvas);
}

void RunPrior(const std::string& detections, const std::string& depth_dir,
              const std::string& camera_yaml, const std::string& calibration_yaml,
              const std::string& out, const std::string& frames_dir, const std::string& picture,
              const prior::PriorOptions& options, const std::string& urdf) {
  HumanPrior prior = prior::ExtractHumanPriorFromFiles(detections, depth_dir, camera_yaml,
                                                         calibration_yaml, options);
  if (!urdf.empty()) {
    // f_map's reach, with the robot at its calibration pose (base rotation 0).
    const twin::RobotModel robot = twin::RobotModel::LoadUrdf(urdf);
    const twin::StretchIk ik(robot);
    prior::KeepWithinReach(prior, robot, ik, robot.ZeroPositions());
  }
  prior::SavePriorYaml(prior, out);
  int detected = 0;
  for (const PriorTrackSample& s : prior.track) detected += s.detected;
  std::printf(
      "Prior of %s: %zu frames; the %s hand (%s), detected in %d\n", detections.c_str(),
      prior.track.size(), prior::HandSideName(prior.hand),
      options.hand == prior::HandChoice::kAuto ? "in object contact most often" : "asked for",
      detected);
  std::printf(
      "interaction: frames %d..%d, t_interaction %.3f s, t_end %.3f s (%.2f s of contact)\n",
      prior.frame_interaction, prior.frame_end, prior.t_interaction_s, prior.t_end_s,
      prior.t_end_s - prior.t_interaction_s);
  auto print = [](const char* name, const Eigen::Vector3d& p, const char* extra) {
    std::printf("%-13s [%7.3f, %7.3f, %7.3f] m in B%s\n", name, p.x(), p.y(), p.z(), extra);
  };
  char mid_extra[64];
  std::snprintf(mid_extra, sizeof(mid_extra), "  (half way along the path, t %.3f s)",
                prior.t_mid_s);
  print("w_interaction", prior.h_interaction_B, "");
  print("w_mid", prior.h_mid_B, mid_extra);
  print("w_end", prior.h_end_B, "");
  if (prior.surface_normal_B.allFinite()) {
    std::printf("surface around w_interaction: normal [%.2f, %.2f, %.2f] (%d inliers)\n",
                prior.surface_normal_B.x(), prior.surface_normal_B.y(), prior.surface_normal_B.z(),
                prior.surface_inliers);
  }
  std::printf("approach [%.2f, %.2f, %.2f]%s; yaw and pitch from the %s -> yaw %.1f deg, pitch %.1f deg; roll %.1f deg (%s)\n",
              prior.approach_B.x(), prior.approach_B.y(), prior.approach_B.z(),
              prior.approach_from_track ? "" : " (none in the track: neutral)",
              prior.orientation_from.c_str(),
              prior.yaw_rad * kDeg, prior.pitch_rad * kDeg, prior.roll_rad * kDeg,
              prior.roll_from_wrist ? "from the wrist orientation" : "no wrist orientation: 0");
  std::printf("gripper %s (object contact in %.0f %% of the segment's detected frames)\n",
              prior.grasp ? "closed" : "open", prior.grasp_contact_fraction * 100.0);
  if (prior.reach.limited) {
    std::printf(
        "reach: the hand leaves %s's range at frame %d; the robot follows %.0f %% of the path:\n",
        prior.reach.joint.c_str(), prior.reach.frame_end, prior.reach.kept_arc_fraction * 100.0);
    print("psi w_mid", prior.psi.w_mid(), "");
    print("psi w_end", prior.psi.w_end(), "");
  }
  std::printf("wrote %s\n", out.c_str());
  if (picture.empty()) return;
  const CameraModel camera = calibration::LoadCameraYaml(camera_yaml);
  const Pose X_BC = calibration::LoadCalibrationYaml(calibration_yaml).X_BC;
  std::string backdrop;
  const cv::Mat image = Backdrop(prior, frames_dir, depth_dir, &backdrop);
  DrawPicture(prior, camera, X_BC, image, backdrop, picture);
  std::printf("wrote %s\n", picture.c_str());
}

}  // namespace

void AddPriorCommand(CLI::App& app, int* exit_code) {
  CLI::App* cmd = app.add_subcommand(
      "prior", "Extract the human prior Ψ (waypoints, wrist, gripper in B) from one demonstration");
  auto detections = std::make_shared<std::string>();
  auto depth = std::make_shared<std::string>();
  auto camera = std::make_shared<std::string>();
  auto calibration = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto frames = std::make_shared<std::string>();
  auto picture = std::make_shared<std::string>();
  auto hand = std::make_shared<std::string>("auto");
  auto options = std::make_shared<prior::PriorOptions>();
  auto urdf = std::make_shared<std::string>();
  auto no_reach = std::make_shared<bool>(false);
  cmd->add_option("--detections", *detections, "detections.jsonl (100DOH, one line per frame)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--depth", *depth, "Folder of 16-bit depth PNGs (mm) named 000000.png by frame")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--camera", *camera, "camera.yaml of the colour camera (depth aligned to it)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--calibration", *calibration, "calibration.yaml (X_BC)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", *out, "Where to write prior.yaml")->required();
  cmd->add_option("--frames", *frames, "Colour frames named like the depth frames, for --picture")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--picture", *picture,
                  "Write a PNG: hand track, waypoints and the contact signal");
  cmd->add_option("--hand", *hand, "Which hand: auto (the one in contact most often), L or R")
      ->check(CLI::IsMember({"auto", "L", "R"}))
      ->capture_default_str();
  cmd->add_option("--min-score", options->min_hand_score, "Ignore hands scored below this")
      ->capture_default_str();
  cmd->add_option("--sg-window", options->sg_window_frames, "Savitzky-Golay window (odd, frames)")
      ->capture_default_str();
  cmd->add_option("--sg-order", options->sg_order, "Savitzky-Golay polynomial degree")
      ->capture_default_str();
  cmd->add_option("--contact-threshold", options->contact_threshold,
                  "Smoothed contact above this is contact")
      ->capture_default_str();
  cmd->add_option("--min-contact-frames", options->min_contact_frames,
                  "Shortest contact segment (frames)")
      ->capture_default_str();
  cmd->add_option("--hand-depth-offset", options->hand_depth_offset_m,
                  "Grasp centre behind the visible hand surface (m)")
      ->capture_default_str();
  cmd->add_option("--urdf", *urdf,
                  "The robot whose reach Ψ is kept within (default: assets/stretch/stretch.urdf)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-reach", *no_reach,
                "Write the human's waypoints even where the robot cannot reach them");
  cmd->callback([=] {
    prior::PriorOptions o = *options;
    o.hand = *hand == "L"   ? prior::HandChoice::kLeft
             : *hand == "R" ? prior::HandChoice::kRight
                            : prior::HandChoice::kAuto;
    std::string why;
    if (!o.IsValid(&why)) throw std::invalid_argument("prior: " + why);
    RunPrior(*detections, *depth, *camera, *calibration, *out, *frames, *picture, o,
             *no_reach ? std::string() : urdf->empty() ? DefaultStretchUrdf() : *urdf);
    *exit_code = 0;
  });
}

}  // namespace whirl::apps
